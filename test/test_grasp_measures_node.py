# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""The optional measures in the node: /diagnostics keys and the bounded-rate epsilon timer."""
import math
from pathlib import Path
import time

from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.param_file import load_config
from grasp_stiffness_ros.ros.diagnostics import grasp_status
from grasp_support import squeeze_wrench
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'


def _values(status):
    return {kv.key: kv.value for kv in status.values}


def _fed(cfg):
    core = MonitorCore(cfg)
    rng = np.random.default_rng(4)
    for j, f in enumerate(cfg.contacts):
        ft = rng.normal(size=3) * 0.5
        core.on_wrench(j, 1000, f.frame_id, squeeze_wrench(f, 5.0, tangential=ft, torsion=1e-3))
    core.flush()
    assert core.last_state is not None
    return core


def test_diagnostics_carry_the_measures():
    cfg = load_config(CONFIG)
    core = _fed(cfg)
    off = _values(grasp_status('grasp_monitor', cfg, core, core.last_state, ()))
    assert off['index_std'] == off['natural_frequency_min'] == off['epsilon'] == 'nan'
    on = cfg.with_changes({
        **{f'contacts.{f}.force_noise_std': 0.02 for f in cfg.fingers},
        'object.mass': 0.2, 'object.inertia': [2e-4, 2e-4, 2e-4, 0.0, 0.0, 0.0],
        'ferrari_canny': True})
    core = _fed(on)
    state = core.last_state
    eps = core.pipeline.epsilon_of(state)
    values = _values(grasp_status('grasp_monitor', on, core, state, ()))
    assert float(values['index_std']) == pytest.approx(state.index_std) and state.index_std > 0
    assert float(values['natural_frequency_min']) == pytest.approx(state.natural_frequency_min)
    assert float(values['epsilon']) == eps > 0.0
    assert int(values['epsilon_stamp_ns']) == state.stamp_ns


def test_node_computes_epsilon_at_its_rate():
    rclpy = pytest.importorskip('rclpy')
    from grasp_stiffness_ros.ros.node import GraspMonitorNode

    cfg = load_config(CONFIG)
    overrides = [rclpy.parameter.Parameter(k, value=v) for k, v in (
        ('ferrari_canny', True), ('ferrari_canny_rate', 50.0))]
    params = dict(cfg.parameters)
    overrides += [rclpy.parameter.Parameter(k, value=list(v) if isinstance(v, tuple) else v)
                  for k, v in params.items() if k.startswith('contacts.')
                  and k.endswith(('sensor_position', 'sensor_orientation'))]
    overrides += [rclpy.parameter.Parameter('fingers', value=list(cfg.fingers))]
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = GraspMonitorNode(context=context, parameter_overrides=overrides)
        try:
            core = node.monitor
            for j, f in enumerate(node.config.contacts):
                core.on_wrench(j, 5000, f.frame_id, squeeze_wrench(f, 5.0))
            core.flush()
            executor = rclpy.executors.SingleThreadedExecutor(context=context)
            executor.add_node(node)
            deadline = time.monotonic() + 10.0
            while core.pipeline.last_epsilon is None and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
            assert core.pipeline.last_epsilon is not None
            stamp, eps = core.pipeline.last_epsilon
            assert stamp == core.last_state.stamp_ns and eps > 0.0 and math.isfinite(eps)
            executor.shutdown()
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
