"""C emission for the sympy derivations (development time only; issue 17, item 2).

A derive script that writes numpy code from its sympy expressions also writes, from the
same expressions and the same common-subexpression elimination, a C twin into
``components/native/<stem>.c`` and ``<stem>.h``, so that each equation has one source of
truth. A generated C function takes its state arrays and the parameter array ``p``
(``const double *``, in the order of the script's parameter names) and writes the
entries of its matrix row by row into ``out``::

    void <prefix>_<name>(const double eta[5], const double p[21], double out[25]);

The C text is printed by sympy's C99 code printer (``pow`` for powers, ``1.0/2.0`` for
rationals), so that the numbers come out as those of the Python printer's code, to the
last bits where the order of operations is the same.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import sympy as sp
from sympy.printing.c import C99CodePrinter

NATIVE_DIR = Path(__file__).with_name("native")


class Function:
    """One generated function: ``name``, ``arguments`` (``(argument name, joint symbols)``
    pairs, in order), the sympy ``matrix`` and its ``doc`` (one line). ``preamble``:
    ``(symbol, expression)`` definitions in terms of the arguments, written (where used)
    before the common subexpressions (the arm's sines and cosines); ``parameters``:
    ``(array name, symbols)`` in place of the script's parameter array ``p`` (the arm's
    lumped constants ``k``)."""

    def __init__(self, name: str, arguments: Sequence[Tuple[str, Sequence[sp.Symbol]]],
                 matrix: sp.Matrix, doc: str,
                 preamble: Sequence[Tuple[sp.Symbol, sp.Expr]] = (),
                 parameters: Optional[Tuple[str, Sequence[sp.Symbol]]] = None):
        self.name, self.arguments, self.matrix, self.doc = name, tuple(arguments), matrix, doc
        self.preamble, self.parameters = tuple(preamble), parameters


def _comment(text: str) -> str:
    return f"/* {text.replace('*/', '* /')} */"


def _body(prefix: str, function: Function, parameters: Sequence[sp.Symbol],
          printer: C99CodePrinter) -> Tuple[str, str]:
    """The prototype and the definition of one function."""
    entries = list(function.matrix)
    replacements, reduced = sp.cse(entries, symbols=sp.numbered_symbols("x"),
                                   order="canonical")
    used = set()
    for expr in [value for _, value in replacements] + list(reduced):
        used |= expr.free_symbols
    needed = set(used)
    for symbol, value in reversed(function.preamble):
        if symbol in needed:
            needed |= value.free_symbols
    array, parameters = function.parameters or ("p", parameters)

    def declared(name, count):
        return f"const double {name}[{count}]" if count else f"const double *{name}"
    signature = ", ".join([declared(argument, len(symbols))
                           for argument, symbols in function.arguments]
                          + [declared(array, len(parameters)), f"double out[{len(entries)}]"])
    prototype = f"void {prefix}_{function.name}({signature})"
    lines = [_comment(function.doc), prototype + " {"]
    for argument, symbols in function.arguments:
        taken = [(i, s) for i, s in enumerate(symbols) if s in needed]
        lines.extend(f"    const double {s} = {argument}[{i}];" for i, s in taken)
        if not taken:
            lines.append(f"    (void){argument};")
    lines.extend(f"    const double {symbol} = {printer.doprint(value)};"
                 for symbol, value in function.preamble if symbol in needed)
    taken = [(i, s) for i, s in enumerate(parameters) if s in used]
    lines.extend(f"    const double {s} = {array}[{i}];" for i, s in taken)
    if not taken:
        lines.append(f"    (void){array};")
    lines.extend(f"    const double {symbol} = {printer.doprint(value)};"
                 for symbol, value in replacements)
    lines.extend(f"    out[{i}] = {printer.doprint(entry)};" for i, entry in enumerate(reduced))
    lines.append("}")
    return f"{_comment(function.doc)}\n{prototype};", "\n".join(lines)


def generate_c(stem: str, prefix: str, script: str, title: str,
               functions: Sequence[Function], parameters: Sequence[sp.Symbol],
               joints: int, defines: Sequence[Tuple[str, int]] = (),
               arguments: str = "") -> Dict[Path, str]:
    """``{path: text}`` of ``components/native/<stem>.c`` and ``.h``: the functions named
    ``<prefix>_<name>``, the parameter names in their order (``<prefix>_parameter_names``,
    ``<PREFIX>_PARAMETER_COUNT``), the number of joints (``<PREFIX>_JOINT_COUNT``) and the
    ``defines`` (name, value). ``script`` is the command that regenerates them, ``title`` a
    line on the model, ``arguments`` what the functions take (default: the joint state
    arrays and ``p``)."""
    printer = C99CodePrinter()
    upper = prefix.upper()
    guard = f"MCOSIM_{stem.upper()}_H"
    arguments = arguments or (f"the joint state arrays and p, the parameters in the\n"
                              f" * order of {prefix}_parameter_names,")
    notice = (f"/* GENERATED by {script.split()[-1].rsplit('.', 1)[-1]}.py - do not edit.\n"
              f" * Regenerate with: {script}\n *\n * {title}\n"
              f" * Every function takes {arguments} and writes its matrix row by row into"
              f" out. */\n")
    prototypes, definitions = [], []
    for function in functions:
        prototype, definition = _body(prefix, function, parameters, printer)
        prototypes.append(prototype)
        definitions.append(definition)
    names = ", ".join(f'"{s}"' for s in parameters)
    header = "\n".join([
        notice.rstrip("\n"), f"#ifndef {guard}", f"#define {guard}", "",
        f"#define {upper}_JOINT_COUNT {joints}",
        f"#define {upper}_PARAMETER_COUNT {len(parameters)}",
        *(f"#define {name} {value}" for name, value in defines), "",
        f"extern const char *const {prefix}_parameter_names[{upper}_PARAMETER_COUNT];", "",
        "\n\n".join(prototypes), "", "#endif", ""])
    source = "\n".join([
        notice.rstrip("\n"), "#include <math.h>", "", f'#include "{stem}.h"', "",
        f"const char *const {prefix}_parameter_names[{upper}_PARAMETER_COUNT] = {{{names}}};",
        "", "\n\n".join(definitions), ""])
    return {NATIVE_DIR / f"{stem}.h": header, NATIVE_DIR / f"{stem}.c": source}
