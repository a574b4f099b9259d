"""Hand-made zip archives (``.fmu``, ``.ssp``) for the tests of unsafe and damaged inputs."""
import zipfile
from pathlib import Path


def make_zip(path: Path, entries: dict, link: str = None) -> Path:
    """A zip at ``path`` with ``entries`` (name -> text) and, if ``link`` is given, a
    symbolic-link entry of that name pointing at ``/etc/passwd``."""
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
        if link:
            info = zipfile.ZipInfo(link)
            info.external_attr = 0o120777 << 16  # S_IFLNK | 0777 in the Unix mode bits
            archive.writestr(info, "/etc/passwd")
    return path
