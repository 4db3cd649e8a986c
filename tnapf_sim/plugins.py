"""Parts chosen by name, as Nav2 chooses its plugins: a :class:`Registry` per kind of part.

A registry holds the project's own parts, registered when their module is imported, and finds
parts from other installed packages through a Python entry-point group, loaded the first time a
name is asked for that is not built in. In a package's ``pyproject.toml``::

    [project.entry-points."tnapf_sim.controllers"]
    my_controller = "my_package.control:MyController"

Each entry point loads to what the registry holds (a class or factory); see ``docs/plugins.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, TypeVar

from tnapf_sim.errors import PluginError, suggest

T = TypeVar("T")


class Registry(Generic[T]):
    """Named parts of one kind (``what``: "controller", ...) and their entry-point group."""

    def __init__(self, what: str, group: str, check: Callable[[Any], bool] | None = None) -> None:
        self.what = what
        self.group = group
        self._check = check
        self._parts: dict[str, T] = {}
        self._aliases: dict[str, str] = {}
        self._broken: dict[str, str] = {}  # name -> why its entry point could not be loaded
        self._loaded = False

    def register(self, name: str, part: T, aliases: tuple[str, ...] = ()) -> T:
        """Register ``part`` as ``name`` (and older names as ``aliases``); returns it, so that this
        can decorate a class."""
        if self._check is not None and not self._check(part):
            raise PluginError(f"{part!r} cannot be registered as a {self.what}")
        self._parts[name] = part
        for alias in aliases:
            self._aliases[alias] = name
        return part

    def _load_entry_points(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        from importlib.metadata import entry_points

        for point in entry_points(group=self.group):
            if point.name in self._parts:
                continue  # a built-in part keeps its name
            try:
                part = point.load()
                self.register(point.name, part)
            except Exception as exc:  # a broken plugin is named, not a traceback from deep inside it
                # and breaks only the requests for it, not the other packages' parts
                dist = point.dist.name if getattr(point, "dist", None) is not None else "an installed package"
                self._broken[point.name] = (
                    f"{self.what} {point.name!r} of {dist} ({point.value}, entry point group "
                    f"{self.group}) cannot be loaded: {exc}"
                )

    def reload_entry_points(self) -> None:
        """Look at the installed packages' entry points again on the next unknown name (after a
        package was installed while this process runs)."""
        self._loaded = False
        self._broken.clear()

    def canonical(self, name: str) -> str:
        """The name ``name`` is registered under (an alias gives the name it stands for)."""
        return self._aliases.get(name, name)

    def get(self, name: str) -> T:
        """The part registered as ``name``.

        Raises:
            PluginError: no such part, built in or installed (with the closest name).
        """
        name = self.canonical(name)
        if name not in self._parts:
            self._load_entry_points()
        if name in self._broken:
            raise PluginError(self._broken[name])
        if name not in self._parts:
            known = self.names()
            raise PluginError(
                f"unknown {self.what} {name!r} ({self.what}s: {', '.join(known)}){suggest(name, known)}"
            )
        return self._parts[name]

    def names(self) -> list[str]:
        """Every name that can be asked for, installed parts included, in registration order."""
        self._load_entry_points()
        return list(self._parts)

    def __contains__(self, name: object) -> bool:
        try:
            self.get(str(name))
        except PluginError:
            return False
        return True
