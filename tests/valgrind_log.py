"""Reading valgrind memcheck logs in the tests that run a host under it."""
from __future__ import annotations


def invalid_accesses_in_fmu(valgrind_log: str):
    """The error records of a memcheck log that name a frame in an FMU's binaries."""
    records, current = [], []
    for line in valgrind_log.splitlines():
        text = line.split("== ", 1)[-1] if line.startswith("==") else line
        if not text.strip():
            if current:
                records.append("\n".join(current))
            current = []
        else:
            current.append(text)
    records.append("\n".join(current))
    return [r for r in records if r.startswith(("Invalid", "Mismatched")) and "/binaries/" in r]
