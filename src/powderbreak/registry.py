"""One registry idiom for every pluggable choice (stages, drag laws, velocity profiles...)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Generic, TypeVar

from ._validate import close_matches
from .errors import RegistryError

T = TypeVar("T")


class Registry(Mapping[str, T], Generic[T]):
    """A name → object mapping whose failed look-ups list the valid names and a close match."""

    def __init__(self, kind: str):
        self.kind = kind
        self._items: dict[str, T] = {}

    def register(self, name: str, obj: T | None = None):
        """Add ``obj`` under ``name``; usable as a decorator when ``obj`` is omitted."""
        def add(o: T) -> T:
            if name in self._items:
                raise ValueError(f"{self.kind} {name!r} is registered twice")
            self._items[name] = o
            return o
        return add(obj) if obj is not None else add

    def __getitem__(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            raise RegistryError(
                f"unknown {self.kind} {name!r}{close_matches(name, self._items)}; "
                f"known: {', '.join(sorted(self._items))}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def names(self) -> tuple[str, ...]:
        return tuple(self._items)

