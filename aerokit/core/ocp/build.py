"""From a validated configuration to the transcribed problem: the components built from their
plugins, composed into the vehicle model, the track opened and checked, and the NLP assembled.

Everything the user can get wrong here (a component's bounds, two devices driving one aero-map
element, a car outside its tyre's load range, a corner the car cannot drive) is a ConfigError
or TrackError naming the file and the key, raised before any solve.
"""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import casadi as ca
import numpy as np

from ..config.load import RunConfig
from ..contract.aero import AeroCoefficients, PolynomialAeroMap
from ..contract.errors import AerokitError, ConfigError, InfeasibleProblem, TrackError
from ..contract.interfaces import BuildContext, Track
from ..host.plugins import PluginSet
from ..host.tracks import open_track
from ..host.component_checks import check_components
from ..host.plugin_errors import construction_error
from .assembler import NLPProblem, assemble
from .band import allowed_band
from .chassis_inputs import clashes, input_problems
from .governed import demand_signals, govern
from .mesh import Mesh
from .model import VehicleModel, chassis_names


def _in_component(source, where: str, plugin: str, problem: str) -> str:
    """``problem`` of component ``where`` located in ``source``, naming the plugin once."""
    if problem.startswith(where):
        key, sep, rest = problem.partition(": ")
        return f"{source}: {key} ({plugin}){sep}{rest}"
    return f"{source}: {where} ({plugin}): {problem}"


def build_model(cfg: RunConfig) -> VehicleModel:
    """Instantiate the tyre, powertrain and devices of ``cfg`` and compose the vehicle model."""
    amap = PolynomialAeroMap.load(cfg.aero_map) if cfg.aero_map else None
    ctx = BuildContext(vehicle=cfg.vehicle, aero_map=amap, base_dir=cfg.base_dir)
    problems = []

    def make(comp, where):
        try:
            return comp.cls(name=comp.name, config=comp.config, context=ctx)
        except (ValueError, TypeError) as exc:
            problems.append(f"{comp.source or cfg.source}: {where}: {exc}")
        except ConfigError as exc:  # e.g. an element the aero map lacks: say which file and component asked
            problems.extend(p if _names_a_file(p) else _in_component(comp.source or cfg.source, where, comp.plugin, p)
                            for p in exc.problems)
        except AerokitError:
            raise
        except Exception as exc:  # a bug of the plugin, not of the configuration
            raise construction_error(cfg.registry, comp, exc, cfg.source) from None
        return None

    tyre = make(cfg.tyre, "tyre")
    powertrain = make(cfg.powertrain, "powertrain")
    devices = [make(d, f"devices.{d.name}") for d in cfg.devices]
    # component specs are validated when read; read them now so that bad bounds are reported here
    for comp, conf, where in [(powertrain, cfg.powertrain, "powertrain"),
                              *[(d, c, f"devices.{c.name}") for d, c in zip(devices, cfg.devices)]]:
        if comp is None:
            continue
        try:
            comp.controls()
            comp.parameters()
        except (ValueError, TypeError) as exc:
            problems.append(f"{conf.source or cfg.source}: {where}: {exc}")
        except Exception:  # noqa: S110 - a plugin bug: the contract checks below report it with its plugin
            pass
    problems += shared_elements(cfg, devices)
    if problems:
        raise ConfigError(problems, source=cfg.source)
    # the plugin contract (aerokit.testing checks the same): a broken plugin is a PluginError naming it
    check_components(cfg.registry, [(cfg.tyre, tyre), (cfg.powertrain, powertrain), *zip(cfg.devices, devices)],
                     cfg.source, reserved=chassis_names(cfg.vehicle))
    if problems := chassis_problems(powertrain, devices, cfg):
        raise ConfigError(problems, source=cfg.source)
    demands = demand_signals(powertrain) if any(c.law for c in cfg.devices) else ()
    devices = [govern(d, c.law, f"devices.{c.name}", c.source or cfg.source, demands)
               for d, c in zip(devices, cfg.devices)]
    nominal = amap.nominal if amap is not None else AeroCoefficients()
    if cfg.aero_nominal:  # [aero] nominal = { CD = ... } replaces the map's body coefficients
        nominal = attrs.evolve(nominal, **dict(cfg.aero_nominal))
    if not float(nominal.CD) > 0.0:  # a body without drag, or pushed forward by the air, is no car
        where = (f"{cfg.source}: aero.nominal.CD" if "CD" in dict(cfg.aero_nominal) else
                 f"{amap.source}: nominal.CD" if amap is not None else f"{cfg.source}: aero.map")
        raise ConfigError(f"{where}: the body's drag coefficient must be positive (got {float(nominal.CD):g}): "
                          "a car without drag, or one the air pushes forward, has no meaningful lap", source=cfg.source)
    try:
        model = VehicleModel(vehicle=cfg.vehicle, tyre=tyre, powertrain=powertrain, devices=devices, nominal=nominal)
    except ValueError as exc:
        raise ConfigError(f"{cfg.source}: {exc}", source=cfg.source) from None
    return model


def chassis_problems(powertrain, devices, cfg: RunConfig) -> list[str]:
    """What devices set on the chassis, against this car: a powertrain parameter it has, and each
    replaced parameter set by one device at most (docs/active-systems.md)."""
    params = [q.name for q in powertrain.parameters()]
    keys, out = {}, []
    for comp, dev in zip(cfg.devices, devices):
        specs = [*dev.controls(), *dev.parameters(), *dev.states()]
        inputs = dev.chassis_inputs({x.name: ca.SX.sym(x.name) for x in specs})
        out += [f"{comp.source or cfg.source}: devices.{comp.name}: {p.split(': ', 1)[1]}"
                for p in input_problems(comp.name, inputs, params)]
        keys[comp.name] = list(inputs)
    return out + [f"{cfg.source}: {p}" for p in clashes(keys)]


def shared_elements(cfg: RunConfig, devices) -> list[str]:
    """One element, one device: an aero-map element driven twice would count its increments twice (Eq. 26)."""
    owner: dict[str, int] = {}
    problems = []
    for i, (comp, dev) in enumerate(zip(cfg.devices, devices)):
        if dev is None:
            continue
        mine: set[str] = set()
        try:
            elements = [e for e in dev.elements() if isinstance(e, str)]
        except Exception:  # noqa: S112 - a plugin bug: the contract checks report it with its plugin
            continue
        for element in elements:
            if element in mine:
                what = f"drives aero-map element {element!r} twice"
            elif element in owner:
                j = owner[element]
                what = (f"drives aero-map element {element!r}, which devices.{cfg.devices[j].name} "
                        f"(in {cfg.devices[j].source or cfg.source}) already drives")
            else:
                owner[element] = i
                mine.add(element)
                continue
            problems.append(f"{comp.source or cfg.source}: devices.{comp.name}: {what}; its increments "
                            "would be counted twice (one element, one device): remove one of them or name "
                            "another element")
    return problems


def _names_a_file(problem: str) -> bool:
    """Whether ``problem`` starts with the path of a file ("path: message")."""
    head = problem.split(": ", 1)[0]
    return bool(head) and Path(head).is_file()


def load_track(cfg: RunConfig, plugins: PluginSet) -> Track:
    t = cfg.track
    track = open_track(plugins.registry, t.ref, source=t.source, smoothing=t.smoothing, sectors=t.sectors,
                       flat=t.flat, options=t.source_options)
    key, step = ("max_step", cfg.grid.max_step) if cfg.grid.mesh == "adaptive" else ("step", cfg.grid.step)
    if step > track.length / 10:
        raise ConfigError(f"{cfg.source}: grid.{key}: {step:g} m is longer than a tenth of the track "
                          f"({track.length:.0f} m); use at most {track.length / 10:.1f} m", source=cfg.source)
    check_drivable(track, cfg.vehicle)
    return track


def check_drivable(track: Track, vehicle) -> None:
    """Refuse corners the car cannot drive: an inner edge that folds over (corner radius below the
    width on its inside, where the curvilinear coordinates of Eqs. (1)-(5) break down), or a radius
    below the car's tightest turn, wheelbase / tan(max steering), even along the outer edge."""
    s = np.arange(0.0, track.length, 2.0)  # every 2 m: finer than any corner, cheap on a Fourier centre line
    kappa = track.curvature(s)
    radius = 1.0 / np.maximum(np.abs(kappa), 1e-9)
    left, right = allowed_band(track, vehicle, s)
    inside = np.where(kappa > 0, left, right)  # usable width on the inside of the corner
    outside = np.where(kappa > 0, right, left)
    fold = radius - inside
    origin = getattr(track, "origin", "")
    where = f"track {track.name}" + (f" ({origin})" if origin else "")
    if np.min(fold) <= 0.5:
        i = int(np.argmin(fold))
        raise TrackError(f"{where}: near s = {s[i]:.0f} m the corner radius ({radius[i]:.1f} m) is smaller than "
                         f"the usable width on its inside ({inside[i]:.1f} m): the inner edge folds over. "
                         "Narrow the track there, or smooth the centre line (track.smoothing)")
    tightest = vehicle.wheelbase / math.tan(vehicle.steering.max_angle)
    widest = radius + outside
    if np.min(widest - tightest) < 0:
        i = int(np.argmin(widest - tightest))
        raise TrackError(f"{where}: near s = {s[i]:.0f} m the corner radius is {radius[i]:.1f} m and at most "
                         f"{widest[i]:.1f} m along the outer edge, below the car's tightest turn "
                         f"(wheelbase / tan(vehicle.steering.max_angle) = {tightest:.1f} m). Check the track "
                         "file, smooth it (track.smoothing) or raise vehicle.steering.max_angle")


def check_tyre_loads(model: VehicleModel, cfg: RunConfig) -> None:
    """Refuse a car whose tyres are outside their model at rest: static wheel loads (the first term
    of Eq. 10) outside the tyre's valid load range or not above ``vehicle.min_wheel_load``, or a
    friction coefficient there that is not positive. A solve of such a car has no meaning (the solution's own loads are checked after it)."""
    tyre = model.tyre
    lo, hi = tyre.load_range()
    loads = dict(zip(("front", "rear"), model.static_wheel_loads()))
    mus = {axle: float(ca.DM(tyre.friction(ca.DM(fz)))) for axle, fz in loads.items()}
    shown = ", ".join(f"{axle} {fz / 1e3:.2f} kN" for axle, fz in loads.items())
    name = f"the tyre {cfg.tyre.plugin!r}"
    fix = ("check the masses (vehicle.mass, vehicle.sprung_mass, vehicle.unsprung_mass_front, "
           "vehicle.unsprung_mass_rear) and the tyre's data (the [tyre] table)")
    problems = []
    if not all(lo <= fz <= hi for fz in loads.values()):
        problems.append(f"{cfg.source}: vehicle.mass: the static wheel loads ({shown}) lie outside the valid load "
                        f"range of {name}, {lo / 1e3:g} to {hi / 1e3:.2f} kN; {fix}")
    axle, load = min(loads.items(), key=lambda kv: kv[1])
    if load <= cfg.vehicle.min_wheel_load:  # the NLP's wheel-load bound cannot hold at rest
        problems.append(f"{cfg.source}: vehicle.min_wheel_load: a {axle} wheel carries {load:.0f} N at rest, not "
                        f"more than min_wheel_load ({cfg.vehicle.min_wheel_load:g} N), so no lap keeps its wheels "
                        "loaded; check the masses, vehicle.lf and vehicle.lr")
    if not all(mu > 0 for mu in mus.values()):
        problems.append(f"{cfg.source}: tyre: the friction coefficient of {name} at the static wheel loads "
                        f"({shown}) is " + ", ".join(f"{mu:.3g} ({axle})" for axle, mu in mus.items())
                        + f", not positive; {fix}")
    if problems:
        raise ConfigError(problems, source=cfg.source)


def build_problem(cfg: RunConfig, plugins: PluginSet, mesh: Mesh | None = None) -> NLPProblem:
    """The NLP of ``cfg`` on ``mesh`` (default: the uniform mesh of ``grid.step``)."""
    model = build_model(cfg)
    check_tyre_loads(model, cfg)
    track = load_track(cfg, plugins)
    try:
        return assemble(model, track, cfg.grid, mesh)
    except ValueError as exc:
        raise TrackError(str(exc)) from None
    except InfeasibleProblem as exc:  # an end bound no lap can meet: say which file set it
        raise InfeasibleProblem(f"{cfg.source}: {exc}") from None
