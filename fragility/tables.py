"""Small renderers for tidy tables: Markdown (pipe tables), CSV and LaTeX (tabular).

Written here so that neither ``tabulate`` (for ``DataFrame.to_markdown``) nor ``jinja2`` (for
``DataFrame.to_latex``) is needed. Floats are written with ``floatfmt`` (default 4 significant
digits); NaN and None become an empty cell (Markdown, CSV) or ``--`` (LaTeX).
"""

from __future__ import annotations

import io
import math

import pandas as pd

FORMATS = ("md", "csv", "latex")

_LATEX_ESCAPES = {
    "\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
    "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
}


def format_cell(value, floatfmt: str = ".4g", missing: str = "") -> str:
    """One cell as text: floats with ``floatfmt``, NaN/None as ``missing``, bools as true/false."""
    if value is None:
        return missing
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) or hasattr(value, "dtype") and getattr(value.dtype, "kind", "") == "f":
        value = float(value)
        return missing if not math.isfinite(value) else format(value, floatfmt)
    if hasattr(value, "item"):
        return format_cell(value.item(), floatfmt, missing)
    return str(value)


def to_markdown(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A GitHub pipe table; numeric columns right-aligned."""
    header = [str(c) for c in df.columns]
    body = [[format_cell(v, floatfmt).replace("|", r"\|") for v in row] for row in df.itertuples(index=False)]
    numeric = [pd.api.types.is_numeric_dtype(df[c]) and not pd.api.types.is_bool_dtype(df[c]) for c in df.columns]
    widths = [max([len(h)] + [len(r[i]) for r in body] + [3]) for i, h in enumerate(header)]

    def line(cells):
        return "| " + " | ".join(c.rjust(w) if num else c.ljust(w) for c, w, num in zip(cells, widths, numeric)) + " |"

    rule = "|" + "|".join((("-" * (w + 1)) + ":") if num else ("-" * (w + 2)) for w, num in zip(widths, numeric)) + "|"
    return "\n".join([line(header), rule] + [line(r) for r in body]) + "\n"


def to_csv(df: pd.DataFrame, floatfmt: str | None = None) -> str:
    """CSV text (full precision unless ``floatfmt`` is given)."""
    buf = io.StringIO()
    df.to_csv(buf, index=False, float_format=(lambda v: format(v, floatfmt)) if floatfmt else None, lineterminator="\n")
    return buf.getvalue()


def latex_escape(text: str) -> str:
    return "".join(_LATEX_ESCAPES.get(ch, ch) for ch in str(text))


def to_latex(df: pd.DataFrame, floatfmt: str = ".4g", caption: str | None = None) -> str:
    """A booktabs ``tabular`` (inside a ``table`` when ``caption`` is given)."""
    numeric = [pd.api.types.is_numeric_dtype(df[c]) and not pd.api.types.is_bool_dtype(df[c]) for c in df.columns]
    spec = "".join("r" if num else "l" for num in numeric)
    lines = [rf"\begin{{tabular}}{{{spec}}}", r"\toprule",
             " & ".join(latex_escape(c) for c in df.columns) + r" \\", r"\midrule"]
    for row in df.itertuples(index=False):
        lines.append(" & ".join(latex_escape(format_cell(v, floatfmt, missing="--")) for v in row) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    if caption:
        lines = [r"\begin{table}", r"\centering", rf"\caption{{{latex_escape(caption)}}}"] + lines + [r"\end{table}"]
    return "\n".join(lines) + "\n"


def render(df: pd.DataFrame, fmt: str, floatfmt: str = ".4g", caption: str | None = None) -> str:
    """``df`` as ``fmt`` (one of :data:`FORMATS`)."""
    if fmt == "md":
        return to_markdown(df, floatfmt)
    if fmt == "csv":
        return to_csv(df)
    if fmt == "latex":
        return to_latex(df, floatfmt, caption)
    raise ValueError(f"unknown table format {fmt!r}; expected one of {FORMATS}")


def render_sections(tables: dict[str, pd.DataFrame], fmt: str, floatfmt: str = ".4g") -> str:
    """Several named tables one after another: Markdown headings, ``# name`` CSV lines, LaTeX captions."""
    parts = []
    for name, df in tables.items():
        if fmt == "md":
            parts.append(f"## {name}\n\n" + (to_markdown(df, floatfmt) if len(df.columns) else "(empty)\n"))
        elif fmt == "csv":
            parts.append(f"# {name}\n" + to_csv(df))
        else:
            parts.append(to_latex(df, floatfmt, caption=name) if len(df.columns) else f"% {name}: empty\n")
    return "\n".join(parts)
