"""kernels.runtime: the Taichi set-up the kernels rely on."""

import pytest

ti = pytest.importorskip("taichi")

from kernels import runtime  # noqa: E402


def test_a_compile_error_still_names_file_line_and_function(taichi_ready):
    """With the cheap source positions of Taichi's front end (kernels.runtime.cheap_source_positions),
    an error in kernel code still says where it is: the file, the line of the offending expression
    and the function (only the caret lines under the source are gone)."""
    assert runtime.cheap_source_positions()

    @ti.kernel
    def broken(x: ti.types.ndarray(dtype=ti.f64, ndim=1)):
        for i in range(x.shape[0]):
            x[i] = undefined_name_here * 2.0  # noqa: F821

    with pytest.raises(Exception) as err:
        broken(__import__("numpy").zeros(2))
    with open(__file__, encoding="utf-8") as f:
        line = next(n for n, src in enumerate(f, start=1) if "x[i] = undefined_name_here" in src)
    text = str(err.value)
    assert "undefined_name_here" in text
    assert f'File "{__file__}", line {line}, in broken' in text
