"""Module paths kept from before the package was split into layers.

``meshcurv.compat``, ``meshcurv.meshes``, ``meshcurv.flags``, ``meshcurv.shape`` and the
application and scale-out modules (``meshcurv.geodesic``, ``meshcurv.flow``,
``meshcurv.multiscale``, ``meshcurv.features``, ``meshcurv.segment``, ``meshcurv.batch``,
``meshcurv.chunked``) are the names the README and the first examples use;
``meshcurv.shape_analysis`` and ``meshcurv.remesh`` are the application modules of the same
kind added since. Each is
the module it names under its new path, imported on first use: ``import meshcurv.compat`` and
``from meshcurv.meshes import torus`` give ``meshcurv.reference.btm`` and
``meshcurv.reference.meshes`` themselves, not copies.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys

#: short name under ``meshcurv`` -> the module it stands for
ALIASES = {
    "compat": "meshcurv.reference.btm",
    "meshes": "meshcurv.reference.meshes",
    "flags": "meshcurv.mesh.flags",
    "shape": "meshcurv.stages.shape",
    "geodesic": "meshcurv.applications.geodesic",
    "flow": "meshcurv.applications.flow",
    "multiscale": "meshcurv.applications.multiscale",
    "features": "meshcurv.applications.features",
    "segment": "meshcurv.applications.segment",
    "shape_analysis": "meshcurv.applications.shape_analysis",
    "remesh": "meshcurv.applications.remesh",
    "batch": "meshcurv.scale.batch",
    "chunked": "meshcurv.scale.chunked",
}


class _AliasLoader(importlib.abc.Loader):
    def __init__(self, target: str):
        self.target = target

    def create_module(self, spec):
        module = importlib.import_module(self.target)
        self.spec = module.__spec__
        return module

    def exec_module(self, module) -> None:
        """Give the module back its own spec (the import system sets the alias's on it)."""
        module.__spec__ = self.spec


class AliasFinder(importlib.abc.MetaPathFinder):
    """Finds ``meshcurv.<alias>`` as the module of :data:`ALIASES` it stands for."""

    def find_spec(self, fullname, path=None, target=None):
        """The spec of an alias, or ``None`` for every other name."""
        package, _, name = fullname.rpartition(".")
        if package != "meshcurv" or name not in ALIASES:
            return None
        return importlib.util.spec_from_loader(fullname, _AliasLoader(ALIASES[name]))


def install() -> None:
    """Put :class:`AliasFinder` first on ``sys.meta_path``, once."""
    if not any(isinstance(f, AliasFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, AliasFinder())


def resolve(name: str):
    """The module an alias stands for (module ``__getattr__`` of the package)."""
    if name not in ALIASES:
        raise AttributeError(f"module 'meshcurv' has no attribute {name!r}")
    return importlib.import_module(ALIASES[name])
