"""The README's Python program runs and prints what it says."""

import contextlib
import io
import os
import re

from conftest import ROOT


def test_the_readmes_python_block_runs(monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text[text.index("### From Python") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    expected = re.search(r"# (.*)$", code.split("print(")[1].splitlines()[0]).group(1).strip()
    assert out.getvalue().strip() == expected
    assert os.getcwd() == str(ROOT)
