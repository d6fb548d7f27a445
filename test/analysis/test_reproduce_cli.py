"""`ftde reproduce` as a user runs it: the installed console script, files on disk."""

import json
import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pytest

FTDE = Path(sys.executable).parent / 'ftde'
KEYS = {'response_time_s', 'steady_max_abs_error_rad', 'rms_error_rad', 'peak_torque_nm', 'dissipation_ratio'}


@pytest.fixture(scope='module')
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp('reproduce')
    result = subprocess.run([str(FTDE), 'reproduce', '--out', str(out)], capture_output=True, text=True,
                            timeout=120, env={**os.environ, 'MPLBACKEND': 'Agg'})
    return out, result


def test_exits_zero_and_prints_the_table(reproduction):
    _, result = reproduction
    assert result.returncode == 0, result.stderr
    for law in ('ft_tde', 'ft_tde_ob', 'fidc'):
        assert any(line.startswith(law + ' ') for line in result.stdout.splitlines())


def test_metrics_json_has_every_law_and_key(reproduction):
    out, _ = reproduction
    metrics = json.loads((out / 'metrics.json').read_text())
    assert set(metrics) == {'ft_tde', 'ft_tde_ob', 'fidc'}
    for law, values in metrics.items():
        assert set(values) == KEYS, law
        assert len(values['steady_max_abs_error_rad']) == 2
    assert metrics['fidc']['dissipation_ratio'] is None  # FIDC has no ŵ: reported, not invented
    assert metrics['ft_tde']['response_time_s'] < 0.3


def test_writes_eight_figures_that_are_images(reproduction):
    out, _ = reproduction
    for number in range(1, 9):
        image = matplotlib.image.imread(out / f'fig{number}.png')
        assert image.shape[0] > 200 and image.shape[1] > 200


def test_refuses_short_runs(tmp_path):
    result = subprocess.run([str(FTDE), 'reproduce', '--out', str(tmp_path), '--duration', '1'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert 'at least 5 s' in result.stderr
    assert not (tmp_path / 'metrics.json').exists()
