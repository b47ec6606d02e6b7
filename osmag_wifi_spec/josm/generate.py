"""The three JOSM files, generated from the tag specification, and the copies shipped with the package.

``osmag_wifi_spec/josm/data/`` holds the generated files as package data;
a test fails when they differ from what this module generates, so they
cannot drift from the spec. Regenerate them after changing the spec with::

    python -m osmag_wifi_spec.josm.generate
"""

from __future__ import annotations

import os
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from osmag_wifi_spec.errors import OsmAgFileError
from osmag_wifi_spec.io.atomic import check_writable, write_files_atomic
from osmag_wifi_spec.josm import presets, rules, style

PRESETS = "osmag-wifi.presets.xml"
STYLE = "osmag-wifi.mapcss"
RULES = "osmag-wifi.validator.mapcss"


def presets_xml() -> str:
    """The tagging presets (JOSM's tagging-preset XML): area, passage, AP, fingerprint, fix, root."""
    return presets.render()


def paint_style() -> str:
    """The paint style (MapCSS): areas by type, doors, APs and fingerprints."""
    return style.render()


def validator_rules() -> str:
    """The validator rules (tag-checker MapCSS) mirroring the per-object rules of ``osmag-tool validate``."""
    return rules.render()


#: File name -> generator, in the order the files are written and listed.
FILES: dict[str, Callable[[], str]] = {PRESETS: presets_xml, STYLE: paint_style, RULES: validator_rules}


def generated() -> dict[str, str]:
    """Every file's text, by file name."""
    return {name: make() for name, make in FILES.items()}


def shipped() -> dict[str, str]:
    """The files shipped in the package (``osmag_wifi_spec/josm/data/``), by file name."""
    data = resources.files("osmag_wifi_spec.josm").joinpath("data")
    return {name: data.joinpath(name).read_text("utf-8") for name in FILES}


def export(directory: str | Path, *, overwrite: bool = False, texts: dict[str, str] | None = None) -> list[Path]:
    """Write the three files into ``directory`` (created if missing); return their paths.

    The files are the shipped copies (a test keeps them equal to what the
    spec generates); ``texts`` writes others, such as freshly generated ones.

    Nothing is written when one of the files exists and ``overwrite`` is
    false, or when one cannot be written in full: each file is written to a
    temporary file, and all are renamed into place once all are.

    Raises
    ------
    OsmAgFileError
        If ``directory`` is a file, or a file exists and ``overwrite`` is false.
    """
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise OsmAgFileError("is a file, not a folder", path=folder, hint="give a folder for the three files")
    if folder.is_symlink() and not folder.exists():
        raise OsmAgFileError(f"is a symbolic link to {os.readlink(folder)}, which does not exist", path=folder,
                             hint="create that folder first, or give another")
    texts = shipped() if texts is None else texts
    targets = [folder / name for name in texts]
    if folder.is_dir():
        for target in targets:
            if target.is_dir():  # found before anything is written
                raise OsmAgFileError("is a folder", path=target, hint="remove it, or export into another folder")
            check_writable(target, overwrite=overwrite)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OsmAgFileError(f"cannot create the folder: {exc.strerror or exc}", path=folder) from None
    write_files_atomic({target: text.encode("utf-8") for target, text in zip(targets, texts.values(), strict=True)},
                       overwrite=overwrite)
    return targets


if __name__ == "__main__":
    for path in export(Path(__file__).resolve().parent / "data", overwrite=True, texts=generated()):
        print(f"wrote {path}")
