"""The type stub of the compiled module is checked against the module by mypy.stubtest in
scripts/test; this shows that check catches a stub that drifted from the module."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import brdfkit

pytest.importorskip("mypy")

ALLOWLIST = Path(__file__).resolve().parents[2] / "python" / "stubtest-allowlist.txt"


def stubtest(root):
    env = {"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "mypy.stubtest", "brdfkit", "--allowlist", str(ALLOWLIST)],
                          capture_output=True, text=True, env=env, cwd=root)


def test_stubtest_passes_and_catches_a_drifted_stub(tmp_path):
    pkg = Path(brdfkit.__file__).parent
    good = tmp_path / "good"
    shutil.copytree(pkg, good / "brdfkit")
    r = stubtest(good)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = tmp_path / "bad"
    shutil.copytree(pkg, bad / "brdfkit")
    stub = bad / "brdfkit" / "_brdfkit.pyi"
    text = stub.read_text()
    assert "def eval(self, wi: npt.ArrayLike, wo: npt.ArrayLike, out" in text
    stub.write_text(text.replace("def eval(self, wi: npt.ArrayLike, wo: npt.ArrayLike, out", "def eval(self, wo: npt.ArrayLike, wi: npt.ArrayLike, out"))
    r = stubtest(bad)
    assert r.returncode != 0 and "Brdf.eval" in r.stdout, r.stdout


def test_help_is_useful_on_its_own():
    doc = brdfkit.Model.__doc__
    assert "Model(\"ggx\", alpha=0.3" in doc and "with_params" in doc
    assert "wi" in brdfkit.Brdf.eval.__doc__ and "(N, 3)" in brdfkit.Brdf.eval.__doc__
    for name in ["fit", "rank", "load", "synth", "models"]:
        assert len(getattr(brdfkit, name).__doc__ or "") > 40, name
