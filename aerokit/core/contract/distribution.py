"""Which installed distribution is this aerokit: the one that installed the imported package
(another distribution may carry the name ``aerokit``; its version and entry points are not ours)."""

from __future__ import annotations

import json
from importlib.metadata import Distribution, distributions
from pathlib import Path, PurePath
from urllib.parse import unquote, urlparse

PACKAGE = Path(__file__).resolve().parents[2]  # the folder of the imported aerokit package


def is_this_aerokit(dist: Distribution, package: Path = PACKAGE) -> bool:
    """Whether ``dist`` installed the aerokit package imported from ``package``: one of its files
    is that package's ``__init__.py``, or it is an editable install (PEP 610 ``direct_url.json``)
    of a project folder holding ``package``."""
    init = package / "__init__.py"
    try:
        for f in dist.files or ():
            if PurePath(f).parts[-2:] == ("aerokit", "__init__.py") and Path(dist.locate_file(f)).resolve() == init:
                return True
        direct = json.loads(dist.read_text("direct_url.json") or "{}")
    except (OSError, ValueError, TypeError):
        return False
    url = direct.get("url", "") if isinstance(direct, dict) else ""
    editable = isinstance(direct, dict) and isinstance(direct.get("dir_info"), dict) \
        and direct["dir_info"].get("editable") is True
    if not (editable and isinstance(url, str) and url.startswith("file://")):
        return False
    return package.is_relative_to(Path(unquote(urlparse(url).path)).resolve())


def own_distribution(package: Path = PACKAGE) -> Distribution | None:
    """The installed distribution named aerokit that installed ``package``, or None."""
    for dist in distributions(name="aerokit"):
        if is_this_aerokit(dist, package):
            return dist
    return None
