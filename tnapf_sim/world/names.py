"""How a world's name is read: a world file's path, or a shipped or generated world's name."""

from __future__ import annotations

from pathlib import Path


def generated_shape(text: str) -> bool:
    """``family:SEED...`` that is no existing file's name."""
    head, colon, _ = text.partition(":")
    return bool(colon) and head.isidentifier() and not Path(text).exists()


def names_world_file(text: str) -> bool:
    """Whether :func:`~tnapf_sim.world.resolve_world` reads ``text`` as a world file's path, not
    as a shipped or a generated world's name."""
    candidate = Path(text)
    return not generated_shape(text) and (
        candidate.suffix in (".yaml", ".yml") or candidate.exists() or "/" in text
    )
