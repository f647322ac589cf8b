"""Record files as lines of text: bytes decoded in any common encoding, any line ending.

Ground-motion files come from many agencies and editors: UTF-8, Chinese GBK/GB18030, Japanese
Shift-JIS (cp932), Windows-1252/Latin-1, UTF-16 from Windows Notepad; LF, CRLF, the CR CR LF that a CRLF
file gets when it is copied once more in text mode (the Pacific Engineering PEER files), or old
Mac CR. The headers are text in the local language, the data are ASCII digits. Decoding never
fails (Latin-1 maps every byte), so a header in an unexpected encoding can never break the
reading of the numbers; the encoding that was used is reported.

Line numbers are 1-based and count the lines a text editor shows once CR CR LF, CRLF and CR
are each read as one line break.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from fragility.errors import UserInputError

_BREAK = re.compile(r"\r*\n|\r")
_KANA = re.compile(r"[\u3040-\u30ff]")       # hiragana and full-width katakana
_HALFWIDTH_KANA = re.compile(r"[\uff61-\uff9f]")  # what GBK bytes often decode to in Shift-JIS
#: what the non-ASCII characters of a real GBK or Shift-JIS header are: Latin-1 signs (° ± ×),
#: pinyin, Greek, Cyrillic, punctuation, arrows, maths, box drawing, circled numbers, CJK
#: punctuation, kana, ideographs, full-width forms. Anything else (private use, rare scripts)
#: means the bytes were not in that encoding.
_CJK_TEXT = re.compile(r"[\x00-\x7f\u00a0-\u01ff\u0370-\u04ff\u2000-\u27ff\u2e80-\u30ff\u3100-\u33ff"
                       r"\u4e00-\u9fff\uf900-\ufaff\ufe30-\ufe4f\uff00-\uffef]*")


@dataclass(frozen=True)
class TextLines:
    """The lines of one file (line breaks removed), and how the file was written."""

    path: Path
    lines: tuple[str, ...]
    encoding: str
    line_endings: str

    def where(self, i_line: int | None = None) -> str:
        """``"FILE line N"`` (or ``"FILE"``) for the start of an error message."""
        return f"{self.path}" if i_line is None else f"{self.path} line {i_line}"

    def at(self, i_line: int):
        """A function giving :meth:`where` for ``i_line``, for messages built only on error."""
        return lambda: self.where(i_line)

    def file_metadata(self) -> dict:
        return {"encoding": self.encoding, "line_endings": self.line_endings}


def _guess_cjk(data: bytes) -> tuple[str, str] | None:
    """GB18030 (a superset of GBK) or cp932 (Shift-JIS), whichever reads the bytes plausibly.

    Many GBK byte pairs are also valid Shift-JIS (as half-width katakana), so Shift-JIS is
    plausible only without half-width katakana, and wins over GBK only when it gives kana;
    Chinese files are the more common case here.
    """
    decoded = {}
    for codec in ("gb18030", "cp932"):
        try:
            text = data.decode(codec)
        except UnicodeDecodeError:
            continue
        if _CJK_TEXT.fullmatch(text) and not (codec == "cp932" and _HALFWIDTH_KANA.search(text)):
            decoded[codec] = text
    sjis, gbk = decoded.get("cp932"), decoded.get("gb18030")
    if sjis is not None and (gbk is None or _KANA.search(sjis)):
        return sjis, "shift_jis (cp932)"
    if gbk is not None:
        return gbk, "gbk (gb18030)"
    return None


def _utf16_without_bom(data: bytes) -> str | None:
    """UTF-16 text without a byte-order mark: ASCII digits leave every other byte zero."""
    if len(data) < 4 or len(data) % 2 or data.count(0) < len(data) // 4:
        return None
    codec = "utf-16-le" if data[1::2].count(0) > data[0::2].count(0) else "utf-16-be"
    try:
        return data.decode(codec)
    except UnicodeDecodeError:
        return None


def decode_bytes(data: bytes) -> tuple[str, str]:
    """(text, encoding name): byte-order mark, then UTF-8, UTF-16, GBK / Shift-JIS, cp1252, Latin-1."""
    if data.startswith(b"\xef\xbb\xbf"):
        return data[3:].decode("utf-8", errors="replace"), "utf-8 (BOM)"
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        return data.decode("utf-16", errors="replace"), "utf-16 (BOM)"
    try:
        return data.decode("utf-8"), ("ascii" if data.isascii() else "utf-8")
    except UnicodeDecodeError:
        pass
    text = _utf16_without_bom(data)
    if text is not None:
        return text, "utf-16"
    guess = _guess_cjk(data)
    if guess is not None:
        return guess
    try:
        return data.decode("cp1252"), "cp1252"
    except UnicodeDecodeError:
        return data.decode("latin-1"), "latin-1"


def _line_endings(text: str) -> str:
    n_crcrlf = text.count("\r\r\n")
    n_crlf = text.count("\r\n") - n_crcrlf
    counts = {"CR CR LF": n_crcrlf, "CRLF": n_crlf, "LF": text.count("\n") - n_crlf - n_crcrlf,
              "CR": text.count("\r") - n_crlf - 2 * n_crcrlf}
    kinds = sorted(kind for kind, n in counts.items() if n > 0)
    if not kinds:
        return "none"
    return kinds[0] if len(kinds) == 1 else "mixed (" + ", ".join(kinds) + ")"


def split_lines(text: str) -> tuple[list[str], str]:
    """The lines of ``text`` and a name for its line endings (LF, CRLF, CR CR LF, CR or mixed).

    A trailing DOS end-of-file mark (Ctrl-Z) and NUL padding are dropped.
    """
    text = text.rstrip("\x1a\x00")
    lines = _BREAK.split(text) if "\r" in text else text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines, _line_endings(text)


def read_text_lines(path) -> TextLines:
    """Read and decode ``path``; a missing or unreadable file is one UserInputError line."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise UserInputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UserInputError(f"{path}: is a directory, not a record file") from None
    except OSError as exc:
        raise UserInputError(f"{path}: cannot read ({exc.strerror or exc})") from None
    text, encoding = decode_bytes(data)
    lines, endings = split_lines(text)
    return TextLines(path=path, lines=tuple(lines), encoding=encoding, line_endings=endings)
