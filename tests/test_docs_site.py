"""The documentation site (mkdocs.yml, docs/) builds with ``mkdocs build --strict``.

Strict mode turns every warning into a failure: a page missing from the nav or a link
to a page that does not exist, a reference in docs/api.md to an object granflow does
not have, or a docstring mkdocstrings cannot parse, or a "Parameters" section that
names a parameter the signature lacks. The build reads the sources statically
(griffe, with docs/griffe_attrs.py for the attrs classes' ``__init__``): it imports
and compiles nothing and takes a few seconds. mkdocs and mkdocstrings come with the
``test`` extra (and the ``docs`` extra alone).
"""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_site_builds_strictly(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
         str(ROOT / "mkdocs.yml"), "-d", str(tmp_path / "site")],
        capture_output=True, text=True, timeout=300, cwd=ROOT)  # mkdocs.yml's paths
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "site" / "api" / "index.html").exists()
