"""The listing's names live in one table; the docs show that table, and nothing else renames."""

import re
from pathlib import Path

from backhand.loads.chain_loads import joint_loads  # noqa: F401  (the loads use the table's columns)
from backhand.presets import listing
from backhand.presets.run_defaults import SPECS

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _table(page: str) -> dict[str, str]:
    rows = re.findall(r"^\| `([^`]+)` \| ([^|]+) \|", (DOCS / page).read_text(), re.M)
    return {k: v.strip() for k, v in rows}


def test_docs_show_the_mapping_table():
    shown = _table("listing-input.md")
    for path, symbol in {**listing.CHAIN, **listing.GRIP, **listing.WOBBLING, **listing.STRINGBED_POINTS}.items():
        assert shown.get(path) == symbol, path


def test_joint_load_names_in_the_motion_docs_agree():
    shown = _table("motion.md")
    for column, symbol in listing.JOINT_LOADS.items():
        if column in shown:
            assert shown[column] == symbol, column


def test_every_listed_path_is_a_parameter_and_no_run_time_name_is_a_listing_number():
    for path in {**listing.CHAIN, **listing.GRIP, **listing.WOBBLING}:
        assert path in SPECS, path
    from backhand.components.face import POINT_NAMES
    from backhand.components.stringbed import layout_parameter, rest_length_parameter

    names = [layout_parameter(n, "along") for n in POINT_NAMES] + [rest_length_parameter(29, 42)]
    assert not any(re.search(r"\bP\d\d", name) for name in names)
