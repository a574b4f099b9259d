/* Benchmark model of the native runtime: ``y`` is ``u`` (memoryless), nothing else. The
 * native build of the pythonfmu FMU ``Noop`` (noop_fmu.py) with it measures the floor of
 * one FMI call sequence into a native FMU of ours. */
#include "block.h"
#include "Noop_variables.h"

static int build(Block *block) {
    (void)block;
    return 0;
}

static int compute_outputs(Block *block) {
    block_set(block, "y", block_value(block, "u"));
    return 0;
}

const Model MODEL = {build, compute_outputs, NULL, NULL, 0, 0, 1};
