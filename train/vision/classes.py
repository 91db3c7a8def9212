"""The vision class list: every ontology fixture, part and movable symbol, plus the ``handle`` part.

The world's instance ids map to classes here (``cup_2`` -> ``cup``, ``button_red`` -> ``button``,
``microwave_start`` -> ``microwave``: the start button is drawn as part of its device, as the
ontology has no symbol for it; ``fridge_handle`` -> ``handle``).
"""

from __future__ import annotations

from sim.ontology import Ontology, default_ontology

HANDLE = "handle"


def vision_classes(onto: Ontology | None = None, handle: bool = True) -> list[str]:
    onto = onto or default_ontology()
    names = list(onto.kinds["fixture"]) + list(onto.kinds["part"]) + list(onto.kinds["movable"])
    return names + ([HANDLE] if handle else [])


def class_of(instance: str, classes: list[str] | tuple[str, ...]) -> str | None:
    """The class of a world instance id, or None when it has none in ``classes``."""
    from sim.objects import instance_symbol

    if instance.endswith("_" + HANDLE) and HANDLE in classes:
        return HANDLE
    sym = instance_symbol(instance)
    if sym in classes:
        return sym
    head = instance.rpartition("_")[0]  # a fixture's own part without a symbol: the fixture
    while head:
        if head in classes:
            return head
        head = head.rpartition("_")[0]
    return None
