"""Billet between frictionless platens against the closed form (incompressible neo-Hookean,
plane strain, homogeneous): nominal stress P = mu (lambda - lambda^-3), force = |P| L."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, mpirun_env


def test_frictionless_billet_force_matches_closed_form(tmp_path):
    pytest.importorskip("lammps")
    out = tmp_path / "billet"
    subprocess.run([sys.executable, "-m", "gsph", "run", "billet", "--resolution", "coarse",
                    "--platen", "slip", "--out", str(out)], check=True, cwd=ROOT,
                   env=mpirun_env(), capture_output=True, text=True, timeout=600)
    s = json.loads((out / "summary.json").read_text())
    assert s["platen"] == "slip"
    fs = np.array(s["force_strain"])
    E, nu, L = 1.0, 0.49, 2.54
    mu = E / (2 * (1 + nu))
    assert fs[:, 0].max() > 0.25
    for e in (0.1, 0.2):
        near = np.abs(fs[:, 0] - e) < 0.02
        lam = 1 - e
        ref = abs(mu * (lam - lam ** -3)) * L
        assert abs(fs[near, 1].mean() - ref) < 0.05 * ref, (e, fs[near, 1].mean(), ref)
