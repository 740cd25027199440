"""Checks of integer options that argparse cannot bound (seeds, counts): one clear refusal each."""

from __future__ import annotations

from backhand.errors import InputError

SEED_MAX = 2**32 - 1  # numpy's seed range


def bounded(option: str, value: int | None, low: int, high: int, what: str) -> None:
    if value is not None and not low <= value <= high:
        raise InputError(option, f"{value} is not {what}", f"give {low} to {high}")


def seed(value: int | None) -> None:
    bounded("--seed", value, 0, SEED_MAX, "a random seed")
