"""Constraints on the values of a schema's fields, beyond their types (a positive number, a
probability, a list of 3 numbers, one of some names): declared on the dataclasses of scenario,
problem and scene files as `__checks__ = {"field": CHECK, ...}` and applied by
`systems.yaml_schema` where the YAML line is known. Plain Python: no I/O, no Drake."""

from __future__ import annotations

import dataclasses as dc
import math
from collections.abc import Callable


@dc.dataclass(frozen=True)
class Check:
    """A constraint on one field's value, beyond its type: `test` on a number (every float
    must also be finite unless `infinite`), `length` and `item` on a list, `choices` on a
    string. `expected` says what is allowed, for the message "expected ..., got ..."."""

    expected: str
    test: Callable[[float], bool] | None = None
    infinite: bool = False
    length: tuple[int, ...] = ()
    item: Check | None = None
    choices: tuple[str, ...] = ()

    def allows(self, value: float) -> bool:
        """Whether the number `value` passes (NaN never does)."""
        if math.isnan(value) or (math.isinf(value) and not self.infinite):
            return False
        return self.test is None or bool(self.test(value))


FINITE = Check("a finite number")
POSITIVE = Check("a positive number", lambda v: v > 0)
POSITIVE_OR_INF = Check("a positive number or .inf", lambda v: v > 0, infinite=True)
NON_NEGATIVE = Check("a number >= 0", lambda v: v >= 0)
PROBABILITY = Check("a probability in [0, 1)", lambda v: 0 <= v < 1)
FRACTION = Check("a number in [0, 1]", lambda v: 0 <= v <= 1)
SEED = Check("a seed >= 0", lambda v: v >= 0)
COUNT = Check("an integer >= 1", lambda v: v >= 1)
NON_NEGATIVE_INT = Check("an integer >= 0", lambda v: v >= 0)


def one_of(*names: str) -> Check:
    """A string that is one of `names`."""
    return Check("one of " + ", ".join(repr(n) for n in names), choices=names)


def vector(*lengths: int, item: Check | None = None) -> Check:
    """A list of numbers of one of `lengths` (any length if none), each passing `item`."""
    sizes = " or ".join(str(n) for n in lengths)
    each = f", each {item.expected}" if item is not None else ""
    return Check(f"a list of {sizes} numbers{each}".replace("  ", " "), length=lengths,
                 item=item)




def at_least(n: int) -> Check:
    """An integer >= n."""
    return Check(f"an integer >= {n}", lambda v: v >= n)


def each(check: Check) -> Check:
    """A list whose every item passes `check` (e.g. a list of poses, each `vector(3)`)."""
    return Check(f"a list, each {check.expected}", item=check)
