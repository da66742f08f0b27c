"""The example notebook runs from top to bottom (an error in any cell fails the test)."""

import nbclient
import nbformat

from conftest import ROOT


def test_the_example_notebook_runs(root):
    nb = nbformat.read(ROOT / "python" / "examples" / "quickstart.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    text = "".join(o.get("text", "") for o in outputs)
    assert "err_max" in text and "<Results" in text
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 2, "two figures drawn"
