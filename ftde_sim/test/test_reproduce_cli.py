# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde reproduce` as a user runs it: the installed console script, files on disk."""

import json
import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pytest

FTDE = Path(sys.executable).parent / 'ftde'
KEYS = {
    'response_time_s',
    'steady_max_abs_error_rad',
    'rms_error_rad',
    'peak_torque_nm',
    'dissipation_ratio',
}


@pytest.fixture(scope='module')
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp('reproduce')
    result = subprocess.run(
        [str(FTDE), 'reproduce', '--out', str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, 'MPLBACKEND': 'Agg'},
    )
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
    result = subprocess.run(
        [str(FTDE), 'reproduce', '--out', str(tmp_path), '--duration', '1'],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert 'at least 5 s' in result.stderr
    assert not (tmp_path / 'metrics.json').exists()


def test_paper_parameter_file_reproduces_the_defaults(tmp_path, reproduction):
    """config/paper_section4.yaml states the defaults: running with it gives the same metrics."""
    default_out, _ = reproduction
    config = Path(__file__).resolve().parents[2] / 'config' / 'paper_section4.yaml'
    result = subprocess.run(
        [str(FTDE), 'reproduce', '--out', str(tmp_path), '--no-figures', '--params', str(config)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / 'metrics.json').read_text()) == json.loads(
        (default_out / 'metrics.json').read_text()
    )


def test_parameter_file_changes_the_run(tmp_path, reproduction):
    default_out, _ = reproduction
    params = tmp_path / 'slow.yaml'
    params.write_text('ft_tde:\n  l1: 2.0\n  l2: 5.0\n')
    result = subprocess.run(
        [str(FTDE), 'reproduce', '--out', str(tmp_path), '--no-figures', '--params', str(params)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    slow = json.loads((tmp_path / 'metrics.json').read_text())['ft_tde']['response_time_s']
    assert (
        slow > json.loads((default_out / 'metrics.json').read_text())['ft_tde']['response_time_s']
    )


@pytest.mark.parametrize(
    'text, words',
    [
        ('ft_tde:\n  xi: 1.5\n', 'xi'),
        ('pid:\n  kp: 1\n', 'unknown law'),
        ('ft_tde:\n  h1: 1.0\n', 'does not take'),
        ('[1, 2]\n', 'mapping'),
    ],
)
def test_bad_parameter_file_is_a_clear_error(tmp_path, text, words):
    params = tmp_path / 'bad.yaml'
    params.write_text(text)
    result = subprocess.run(
        [str(FTDE), 'reproduce', '--out', str(tmp_path / 'out'), '--params', str(params)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert words in result.stderr and 'Traceback' not in result.stderr
    assert not (tmp_path / 'out' / 'metrics.json').exists()


def _modules_loaded_by(code):
    """Return the top-level modules a fresh interpreter has loaded after running ``code``."""
    probe = code + '\nimport sys; print(" ".join(sorted({m.split(".")[0] for m in sys.modules})))'
    result = subprocess.run(
        [sys.executable, '-c', probe], capture_output=True, text=True, timeout=120, check=True
    )
    return set(result.stdout.split())


def test_without_figures_matplotlib_is_not_imported(tmp_path):
    loaded = _modules_loaded_by(
        'from pathlib import Path\n'
        'from ftde_sim.reproduce import reproduce\n'
        f'reproduce(Path({str(tmp_path)!r}), figures=False)'
    )
    assert 'ftde_sim' in loaded and 'matplotlib' not in loaded
    assert 'rclpy' not in loaded  # the reproduction needs no ROS


def test_the_analytic_plants_do_not_load_pybullet():
    loaded = _modules_loaded_by(
        'from ftde_sim.plants import TwoLinkPlant, paper_two_link_plant\npaper_two_link_plant()'
    )
    assert 'ftde_sim' in loaded and 'pybullet' not in loaded
