"""The patches that come with analogsim: the teaching examples and the TR65-79 mooring patches.

They are installed with the package (``analogsim/patches`` is the repository's ``patches/``),
so they can be found from any folder::

    import analogsim
    patch = analogsim.load(analogsim.example_path("spring_mass"))

``analogsim examples list`` lists them; ``analogsim examples copy DIR`` copies them into a
folder of your own (``DIR/examples/*.yaml``, ``DIR/mooring/*.yaml``) to edit.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from .errors import PatchError

#: The folders of ``analogsim/patches`` that are installed and listed.
FOLDERS = ("examples", "mooring")


def root() -> Path:
    """The folder holding the installed patches."""
    return Path(__file__).resolve().parent / "patches"


def list_examples():
    """``[(name, title)]`` of every installed patch, ``name`` as ``examples/oscillator``."""
    from .patch import read_yaml
    out = []
    for folder in FOLDERS:
        for f in sorted((root() / folder).glob("*.yaml")):
            doc = read_yaml(f.read_bytes(), file=str(f))
            title = doc.get("title", "") if isinstance(doc, dict) else ""
            out.append((f"{folder}/{f.stem}", str(title)))
    return out


def example_path(name) -> Path:
    """The installed file of an example: ``"spring_mass"``, ``"examples/spring_mass.yaml"``
    or ``"mooring/static_10seg"``; a one-line PatchError naming the known ones otherwise."""
    text = str(name).replace("\\", "/")
    if text.startswith("patches/"):
        text = text[len("patches/"):]
    stem = text[:-5] if text.endswith(".yaml") else text
    candidates = [stem] if "/" in stem else [f"{folder}/{stem}" for folder in FOLDERS]
    for c in candidates:
        path = root() / f"{c}.yaml"
        if path.is_file():
            return path
    known = ", ".join(n for n, _ in list_examples())
    raise PatchError(f"no example {name!r} (examples: {known})", field="example")


def copy_examples(dest) -> list[Path]:
    """Copy every installed patch into ``dest/<folder>/``; refuses to overwrite a file.

    The copies are made in a temporary folder inside ``dest`` and moved into place together,
    so ``dest`` gets all of them or none."""
    dest = Path(dest)
    targets = [(f, dest / folder / f.name) for folder in FOLDERS
               for f in sorted((root() / folder).glob("*.yaml"))]
    clash = [str(t) for _, t in targets if os.path.lexists(t)]
    if clash:
        raise PatchError(f"will not overwrite {clash[0]}" +
                         (f" (and {len(clash) - 1} more)" if len(clash) > 1 else ""),
                         file=str(dest))
    if dest.exists() and not dest.is_dir():
        raise PatchError("not a folder", file=str(dest))
    try:
        dest.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".analogsim-", dir=dest))
        try:
            for src, target in targets:
                (tmp / target.parent.name).mkdir(exist_ok=True)
                shutil.copyfile(src, tmp / target.parent.name / target.name)
            for folder in FOLDERS:
                (dest / folder).mkdir(exist_ok=True)
            for _, target in targets:
                os.replace(tmp / target.parent.name / target.name, target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    except OSError as exc:
        raise PatchError(f"cannot copy the examples: {exc.strerror or exc}",
                         file=str(dest)) from None
    return [t for _, t in targets]
