"""Which format a record file is in, from its content (the extension is only a last hint).

Checked in this order, each by the lines its format defines (see the reader modules):

- ``knet``: K-NET / KiK-net ASCII, line 1 ``Origin Time``, line 14 ``Scale Factor``;
- ``cosmos``: COSMOS V1/V2, line 1 ``(Format v01.20 with 13 text lines)``;
- ``csmip``: CSMIP / CDMG ``.V2``, a line ``... POINTS OF ACCEL DATA EQUALLY SPACED AT ...``;
- ``at2``: PEER, a ``PEER ... STRONG MOTION`` title, or units on line 3 and NPTS on line 4;
- otherwise plain text: ``two-column`` (time, acceleration) or ``one-column`` (values only).
"""

from __future__ import annotations

from fragility.records.cosmos import looks_like_cosmos
from fragility.records.csmip import looks_like_csmip
from fragility.records.knet import looks_like_knet
from fragility.records.peer import looks_like_at2
from fragility.records.plain import PlainScan, plain_layout
from fragility.records.textfile import TextLines

#: format name -> what it is (for messages and ``fragility records show``)
FORMATS = {
    "at2": "PEER .AT2 (NGA-West2, NGA-West1, Pacific Engineering)",
    "knet": "K-NET / KiK-net ASCII (NIED)",
    "cosmos": "COSMOS Volume 1/2 (format v1.20)",
    "csmip": "CSMIP / CDMG corrected .V2",
    "two-column": "plain text: time, acceleration",
    "one-column": "plain text: acceleration values",
}


def detect(text: TextLines) -> tuple[str, PlainScan | None]:
    """(format name, the plain-text scan when the file is plain text, so it is scanned once)."""
    lines = text.lines
    if looks_like_knet(lines):
        return "knet", None
    if looks_like_cosmos(lines):
        return "cosmos", None
    if looks_like_csmip(lines):
        return "csmip", None
    if looks_like_at2(lines) or text.path.suffix.lower() == ".at2":
        return "at2", None
    scan = PlainScan(text)
    return plain_layout(scan), scan


def detect_format(text: TextLines) -> str:
    """The format name (a key of :data:`FORMATS`) of the decoded file ``text``."""
    return detect(text)[0]
