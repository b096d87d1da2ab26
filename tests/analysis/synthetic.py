"""Hand-built results with known answers (no solve): constant speed on a circle or a stadium."""

from __future__ import annotations

import numpy as np

from aerokit.core.results.record import Result, Series, SolverStats, TrackData

G = 9.81
CONFIG = "[vehicle]\nmass = 1000.0\ngravity = 9.81\n"


def make_result(track_s, x, y, heading, kappa, length, v_of_s, *, sectors=(), step=5.0, name="synthetic",
                ay=None, source="synthetic.toml") -> Result:
    """A result driving the centre line (n = 0) at speed ``v_of_s(s)``; ay = v^2 kappa unless given."""
    s = np.arange(0.5 * step, length, step)
    v = v_of_s(s)
    dt = np.diff(np.concatenate([[0.0], s, [length]])) / np.concatenate([[v[0]], 0.5 * (v[1:] + v[:-1]), [v[-1]]])
    t_all = np.cumsum(dt)
    t, laptime = t_all[:-1], float(t_all[-1])
    k = np.interp(s, track_s, kappa, period=length)
    lat = v ** 2 * k if ay is None else ay(s)
    zeros = np.zeros_like(s)
    traj = {"vx": Series(values=v, unit="m/s"), "vy": Series(values=zeros, unit="m/s"),
            "n": Series(values=zeros, unit="m"), "delta": Series(values=zeros + 0.01, unit="rad"),
            "Te": Series(values=zeros, unit="N m"), "Tb": Series(values=zeros, unit="N m"),
            "Gamma_x": Series(values=zeros, unit="N"), "Gamma_y": Series(values=1000.0 * lat / G, unit="N"),
            "ax": Series(values=zeros, unit="m/s^2"), "ay": Series(values=lat, unit="m/s^2")}
    groups = {"states": ("vx", "vy", "n"), "controls": ("delta", "Te", "Tb"), "algebraics": ("Gamma_x", "Gamma_y"),
              "outputs": ("ax", "ay")}
    stats = SolverStats(return_status="Solve_Succeeded", success=True, iterations=1, wall_time=0.0, build_time=0.0,
                        solve_time=0.0, objective=laptime, regularisation=0.0, n_variables=1, n_constraints=1,
                        stages=(), primal_infeasibility=0.0)
    track = TrackData(name=name, origin="synthetic", length=float(length), s=track_s, x=x, y=y, heading=heading,
                      kappa=kappa, width_left=np.full_like(track_s, 6.0), width_right=np.full_like(track_s, 6.0),
                      sectors=tuple(sectors))
    return Result(config_text=CONFIG, config_source=source, created_utc="", aerokit_version="test", command="",
                  plugins=(), components=(), grid={"step": step}, laptime=laptime, sector_times=(laptime,),
                  parameters=(), solver=stats, track=track, s=s, t=t, trajectory=traj, groups=groups,
                  mesh={"s": np.append(s, length)}, warm_start={})


def circle(radius=100.0, v=20.0, sectors=(), **kw) -> Result:
    L = 2 * np.pi * radius
    ts = np.linspace(0.0, L, 2000, endpoint=False)
    th = ts / radius
    return make_result(ts, radius * np.sin(th), radius * (1 - np.cos(th)), th, np.full_like(ts, 1 / radius), L,
                       lambda s: np.full_like(s, v), sectors=sectors, **kw)


def stadium(radius=50.0, straight=300.0, v=None, offset=0.0, **kw) -> Result:
    """Two straights joined by two half circles (left turns); ``offset`` moves the start line
    back along the lap by that many metres (so a corner can run over it)."""
    arc = np.pi * radius
    L = 2 * straight + 2 * arc
    ts = np.linspace(0.0, L, int(L / 2.0), endpoint=False)
    u = np.mod(ts + offset, L)
    kappa = np.where((u % (straight + arc)) >= straight, 1.0 / radius, 0.0)
    heading = np.cumsum(kappa) * (ts[1] - ts[0])
    x = np.cumsum(np.cos(heading)) * (ts[1] - ts[0])
    y = np.cumsum(np.sin(heading)) * (ts[1] - ts[0])
    return make_result(ts, x, y, heading, kappa, L, v or (lambda s: np.full_like(s, 25.0)), **kw)
