"""Option types shared by the subcommands: bounded, finite numbers.

A bad value is refused while click parses the command line, before any work, with the
project's one-line :class:`~metamoran.errors.InputError` naming the option as it is
typed: ``--square-m (expected a finite number > 0, found nan)``.
"""

from __future__ import annotations

import math

import click

from ..errors import InputError

__all__ = ["BoundedNumber"]


class BoundedNumber(click.ParamType):
    """An int or a finite float option of at least (or above) ``minimum``.

    Parameters
    ----------
    kind : {int, float}
        The option's number type.
    minimum : int or float
        The lower bound.
    open_below : bool
        Refuse ``minimum`` itself (``> minimum`` rather than ``>= minimum``).

    Notes
    -----
    ``click.FloatRange`` lets ``nan`` through (every comparison with it is false) and
    ``inf`` too; this type refuses both, and gives the InputError of every other
    option check rather than click's own wording.
    """

    def __init__(self, kind: type = float, *, minimum: float, open_below: bool = False) -> None:
        self.kind = kind
        self.name = "integer" if kind is int else "float"
        self.minimum, self.open_below = minimum, open_below
        noun = "an integer" if kind is int else "a finite number"
        self.expected = f"{noun} {'>' if open_below else '>='} {minimum:g}"

    def convert(self, value, param, ctx):
        """``value`` as ``kind``, or an :class:`InputError` naming the option."""
        try:
            number = self.kind(value)
        except (TypeError, ValueError, OverflowError):
            number = None
        if (
            number is None
            or not math.isfinite(number)
            or number < self.minimum
            or (self.open_below and number == self.minimum)
        ):
            raise InputError(None, _option_name(param), expected=self.expected, found=value)
        return number


def _option_name(param: click.Parameter | None) -> str:
    """The option as the user types it (its longest spelling: ``--interp``)."""
    if param is None:
        return "value"
    if isinstance(param, click.Option):
        return max(param.opts, key=len)
    return param.human_readable_name


def exclusive_workers_and_scheduler(workers: int | None, scheduler: str | None) -> None:
    """Refuse ``--workers`` with ``--scheduler``: the first sizes the local cluster that
    the second replaces (a remote cluster has the workers it has), so one of the two
    would be ignored without a word."""
    if workers is not None and scheduler is not None:
        raise click.UsageError("--workers and --scheduler exclude each other (--workers "
                               "sizes the local Dask cluster that --scheduler replaces)")
