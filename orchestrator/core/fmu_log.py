"""The FMUs' log messages of a run, as kept by their instances, and the log file.

Each instance keeps its latest :data:`~orchestrator.core.binding.LOG_MESSAGES_KEPT`
messages, each cut to :data:`~orchestrator.core.binding.LOG_MESSAGE_CHARACTERS`
characters, and counts the older ones it dropped: a chatty FMU takes bounded memory. The
master puts them in ``results.info["fmu_log"]``; :func:`write_fmu_log` writes them.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Mapping

from .binding import STATUS, FmuInstance


def kept_messages(instances: Mapping[str, FmuInstance]) -> Dict[str, dict]:
    """Per component that logged anything: ``{"dropped": n, "messages": [(status,
    category, text), ...]}``, the status as its name (``"ok"``, ``"error"``, ...)."""
    return {name: {"dropped": instance.messages_dropped,
                   "messages": [(STATUS[s] if 0 <= s < len(STATUS) else str(s), category, text)
                                for s, category, text in instance.messages]}
            for name, instance in instances.items() if instance.messages}


def write_fmu_log(log: Mapping[str, dict], path) -> Path:
    """Write ``log`` (:func:`kept_messages`) as text: one line a message,
    ``component [status] category: text``, after a line saying how many earlier messages
    of that component were not kept, if any."""
    path = Path(path)
    with path.open("w", encoding="utf-8") as handle:
        for name, kept in log.items():
            if kept["dropped"]:
                handle.write(f"{name}: {kept['dropped']} earlier messages not kept\n")
            for status, category, text in kept["messages"]:
                handle.write(f"{name} [{status}] {category}: {text}\n")
    return path
