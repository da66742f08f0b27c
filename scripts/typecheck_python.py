#!/usr/bin/env python3
"""Type-checks what a user of the Python package copies: the README's Python example, the
example notebook's code cells (IPython's `%` lines left out) and python/examples/*.py, with
mypy and pyright against the installed package's stubs (cpharness/_native.pyi, py.typed).
Issue 42: `run.metrics["err_max_mm"]` on an Optional failed both; the typed attributes do not.

    target/ci-venv/bin/python scripts/typecheck_python.py     # needs mypy and pyright installed
"""

import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    if not blocks:
        sys.exit("README.md has no ```python block")
    return blocks[0]


def notebook_code(path: Path) -> str:
    cells = json.loads(path.read_text())["cells"]
    lines = []
    for c in cells:
        if c["cell_type"] == "code":
            source = "".join(c["source"])
            lines += [line for line in source.splitlines() if not line.startswith("%")]
    return "\n".join(lines) + "\n"


def main() -> None:
    folder = Path(tempfile.mkdtemp(prefix="typecheck-"))
    files = {"readme_example.py": readme_example(), "quickstart.py": notebook_code(ROOT / "python/examples/quickstart.ipynb")}
    for p in sorted((ROOT / "python" / "examples").glob("*.py")):
        files[p.name] = p.read_text()
    for name, text in files.items():
        (folder / name).write_text(text)
    names = sorted(files)
    failed = False
    for tool in (["-m", "mypy", "--no-error-summary"], ["-m", "pyright", "--pythonpath", sys.executable]):
        done = subprocess.run([sys.executable, *tool, *names], cwd=folder, capture_output=True, text=True)
        print(f"{tool[1]}: {' '.join(names)}: {'ok' if done.returncode == 0 else 'FAILED'}")
        if done.returncode != 0:
            failed = True
            print(done.stdout + done.stderr)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
