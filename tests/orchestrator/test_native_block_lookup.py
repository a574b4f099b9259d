"""fmus/native/block.c: variables found by name through the block's hash tables, a
vector's elements by the vector's name where they follow each other in the table and one
by one where they do not, and by plain search in a table too large for the slots."""
import ctypes
import subprocess
from pathlib import Path

import pytest

from orchestrator.build.host_loader import compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
RUNTIME = Path(__file__).resolve().parents[2] / "fmus" / "native"

#: A table with a vector in a row (v), one whose elements are apart (w, w[2] before w[1]),
#: scalars, and "count" padding variables p0, p1, ... after them.
DRIVER = r"""
#include <stdio.h>
#include <string.h>
#include "block.h"

#define COUNT (8 + PADDING)
static Variable variables[COUNT];
static char names[COUNT][16];

/* The value of each variable is its position; the checks report what they found. */
int lookups(char *out, size_t size) {
    static const char *const fixed[8] = {"a", "v[1]", "v[2]", "v[3]", "w[2]", "b", "w[1]",
                                         "c"};
    double values[COUNT], v[3], w[2], x[3];
    for (int i = 0; i < COUNT; i++) {
        if (i < 8) snprintf(names[i], sizeof names[i], "%s", fixed[i]);
        else snprintf(names[i], sizeof names[i], "p%d", i - 8);
        variables[i] = (Variable){names[i], (unsigned)i, INPUT, 0.0, 0.0, 0.0, "", REAL, NULL};
        values[i] = i;
    }
    Block block;
    memset(&block, 0, sizeof block);
    block.variables = variables, block.count = COUNT, block.values = values;
    block_vector(&block, "v", 3, v);
    block_vector(&block, "w", 2, w);
    const double y[3] = {-1.0, -2.0, -3.0};
    block_set_vector(&block, "v", 3, y);
    block_vector(&block, "v", 3, x);
    snprintf(out, size, "a=%d c=%d last=%d unknown=%d v=%g,%g,%g w=%g,%g set=%g,%g,%g",
             block_index(&block, "a"), block_index(&block, "c"),
             block_index(&block, names[COUNT - 1]), block_index(&block, "v[4]"),
             v[0], v[1], v[2], w[0], w[1], x[0], x[1], x[2]);
    return 0;
}
"""


def lookups(tmp_path, padding: int) -> str:
    source = tmp_path / "driver.c"
    source.write_text(DRIVER)
    library = tmp_path / f"lookup{padding}.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", f"-DPADDING={padding}", f"-I{RUNTIME}", "-o", str(library),
                    str(source), str(RUNTIME / "block.c"), "-lm"], check=True)
    out = ctypes.create_string_buffer(256)
    ctypes.CDLL(str(library)).lookups(out, len(out))
    return out.value.decode()


@pytest.mark.parametrize("padding", [0, 150, 300])
def test_names_vectors_and_tables_too_large_for_the_slots(tmp_path, padding):
    """A small table, one of 158 variables in the 256 slots (long probe sequences) and
    one beyond three quarters of them (searched name by name): the same positions."""
    last = 7 + padding
    assert lookups(tmp_path, padding) == (f"a=0 c=7 last={last} unknown=-1 v=1,2,3 w=6,4 "
                                          f"set=-1,-2,-3")
