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
"""
Tests of grasp_stiffness_ros.cdr against rosbags' (de)serializer, both directions.

The WrenchStamped decoders (vectorised and scalar) and the template serializers of the
monitor's outputs; and that the node's import chain does not reach the bag package.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import struct
import subprocess
import sys

import grasp_stiffness_ros
from grasp_stiffness_ros.cdr import (decode_wrench_stamped, decode_wrench_stamped_messages,
                                     float64_cdr, float64_multiarray_cdr, pose_array_cdr,
                                     pose_array_cdr_values, stiffness_cdr, WRENCH_STAMPED,
                                     wrench_stamped_from_cdr)
import numpy as np
import pytest

rosbags_typesys = pytest.importorskip('rosbags.typesys')
TS = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
T = TS.types
T0 = 1_700_000_000_000_000_000


def make(sec, nsec, frame, values):
    """Make a rosbags WrenchStamped."""
    vec = T['geometry_msgs/msg/Vector3']
    return T[WRENCH_STAMPED](
        T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nsec), frame),
        T['geometry_msgs/msg/Wrench'](vec(*values[:3]), vec(*values[3:])))


def serialize(msg, little=True):
    return bytes(TS.serialize_cdr(msg, WRENCH_STAMPED, little_endian=little))


def expected(msg):
    w = msg.wrench
    return (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec,
            msg.header.frame_id,
            [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z])


def check(batch, msgs):
    assert batch.ok.all()
    for i, msg in enumerate(msgs):
        stamp, frame, values = expected(msg)
        assert batch.stamp_ns[i] == stamp
        assert batch.frame_ids[batch.frame_index[i]] == frame
        assert batch.wrench[i].tolist() == values


@pytest.mark.parametrize('little', [True, False])
@pytest.mark.parametrize('length', [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 50])
def test_every_frame_length_and_endianness(length, little):
    frame = ''.join(chr(ord('a') + i % 26) for i in range(length))
    msgs = [make(1_700_000_000 + i, 999_999_999 - i, frame, [i, -2.5, 3e-9, 1e300, -0.0, 7])
            for i in range(5)]
    raws = [serialize(m, little) for m in msgs]
    assert raws[0][1] == (1 if little else 0)
    check(decode_wrench_stamped_messages(raws), msgs)
    for raw, msg in zip(raws, msgs):  # the node's scalar decoder reads the same
        stamp, frame, values = expected(msg)
        assert wrench_stamped_from_cdr(raw) == (stamp, frame, tuple(values))


def test_big_endian_by_hand():
    """A CDR_BE payload written byte by byte from the spec, not by any serializer."""
    frame = b'abc\x00'
    body = struct.pack('>iI', -3, 123) + struct.pack('>I', len(frame)) + frame
    body += b'\x00' * ((-len(body)) % 8) + struct.pack('>6d', 1, 2, 3, 4, 5, 6)
    raw = b'\x00\x00\x00\x00' + body
    batch = decode_wrench_stamped_messages([raw])
    assert batch.ok.all()
    assert batch.stamp_ns[0] == -3 * 10**9 + 123
    assert batch.frame_ids[batch.frame_index[0]] == 'abc'
    assert batch.wrench[0].tolist() == [1, 2, 3, 4, 5, 6]
    assert wrench_stamped_from_cdr(raw) == (-3 * 10**9 + 123, 'abc', (1, 2, 3, 4, 5, 6))
    msg = TS.deserialize_cdr(raw, WRENCH_STAMPED)
    assert msg.header.frame_id == 'abc' and msg.wrench.torque.z == 6


def test_mixed_lengths_endianness_and_frames_keep_input_order():
    rng = np.random.default_rng(7)
    msgs, raws = [], []
    for i in range(600):
        length = int(rng.choice([0, 1, 3, 7, 8, 50]))
        frame = ''.join(rng.choice(list('xyz_09'), length)) if length else ''
        msg = make(int(rng.integers(-2**31, 2**31)), int(rng.integers(0, 10**9)), frame,
                   rng.normal(size=6).tolist())
        msgs.append(msg)
        raws.append(serialize(msg, bool(rng.integers(0, 2))))
    check(decode_wrench_stamped_messages(raws), msgs)


def test_many_distinct_frames_uses_the_sorting_path():
    msgs = [make(i, 0, f'frame_{i % 40:02d}', [i, 0, 0, 0, 0, 0]) for i in range(200)]
    batch = decode_wrench_stamped_messages([serialize(m) for m in msgs])
    check(batch, msgs)
    assert len(batch.frame_ids) == 40


def test_uniform_stride_view_and_gather_agree():
    """Evenly spaced payloads go through a strided view, others through a gather."""
    msgs = [make(i, i, 'f1_ft_link', [i, 1, 2, 3, 4, 5]) for i in range(50)]
    raws = [serialize(m) for m in msgs]
    blob = b''.join(raws)
    size = len(raws[0])
    even = decode_wrench_stamped(blob, np.arange(50) * size, np.full(50, size))
    check(even, msgs)
    order = np.random.default_rng(3).permutation(50)
    shuffled = decode_wrench_stamped(blob, order * size, np.full(50, size))
    check(shuffled, [msgs[i] for i in order])


def test_rejects_what_rosbags_rejects():
    good = serialize(make(1, 2, 'abc', [1, 2, 3, 4, 5, 6]))
    no_nul = good[:19] + b'x' + good[20:]             # terminator of 'abc\0' overwritten
    assert good[19] == 0
    zero_len = good[:12] + b'\x00\x00\x00\x00' + good[16:]
    xcdr2 = good[:1] + b'\x07' + good[2:]             # CDR2_LE: other alignment rules
    short = good[:-1]
    long = good + b'\x00' * 4                          # more than 3 trailing bytes
    padded = good + b'\x00' * 3                        # up to 3 are accepted, like rosbags
    batch = decode_wrench_stamped_messages([good, no_nul, zero_len, xcdr2, short, long, padded,
                                            b'\x00\x01'])
    assert batch.ok.tolist() == [True, False, False, False, False, False, True, False]
    assert batch.frame_index[~batch.ok].tolist() == [-1] * 6
    scalar = [wrench_stamped_from_cdr(r) is not None
              for r in [good, no_nul, zero_len, xcdr2, short, long, padded, b'\x00\x01']]
    assert scalar == batch.ok.tolist()
    for raw, accepted in zip([no_nul, zero_len, xcdr2, short, long, padded],
                             [False, False, False, False, False, True]):
        try:
            TS.deserialize_cdr(raw, WRENCH_STAMPED)
            rosbags_accepts = True
        except Exception:  # noqa: BLE001
            rosbags_accepts = False
        assert rosbags_accepts == accepted


def test_non_utf8_frame_is_left_to_the_fallback():
    good = serialize(make(1, 2, 'abc', [0] * 6))
    bad = good[:16] + b'\xff' + good[17:]
    batch = decode_wrench_stamped_messages([good, bad])
    assert batch.ok.tolist() == [True, False]
    assert wrench_stamped_from_cdr(bad) is None
    assert wrench_stamped_from_cdr(memoryview(good)) == (1_000_000_002, 'abc', (0.0,) * 6)


def test_payload_outside_buffer_raises():
    with pytest.raises(ValueError, match='past the end'):
        decode_wrench_stamped(b'\x00' * 10, [0], [80])


def test_empty_input():
    batch = decode_wrench_stamped(b'', np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
    assert batch.stamp_ns.shape == (0,) and batch.wrench.shape == (0, 6)


# -- encoding -------------------------------------------------------------------------------------
def ser(msg):
    return bytes(TS.serialize_cdr(msg, msg.__msgtype__))


def pose_array(stamp_ns, frame, pos, quat):
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    point, quaternion = T['geometry_msgs/msg/Point'], T['geometry_msgs/msg/Quaternion']
    return T['geometry_msgs/msg/PoseArray'](
        header=T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nsec), frame),
        poses=[T['geometry_msgs/msg/Pose'](point(*p), quaternion(*q)) for p, q in zip(pos, quat)])


def multiarray(data, dims, offset=0):
    dim = T['std_msgs/msg/MultiArrayDimension']
    return T['std_msgs/msg/Float64MultiArray'](
        layout=T['std_msgs/msg/MultiArrayLayout'](dim=[dim(*d) for d in dims],
                                                  data_offset=offset),
        data=np.asarray(data, dtype=np.float64))


def test_template_serializers_are_byte_identical_to_rosbags():
    rng = np.random.default_rng(2)
    for value in (0.0, -1.5, 1e300, float('inf')):
        assert float64_cdr(value) == ser(T['std_msgs/msg/Float64'](data=value))
    stiffness = rng.normal(size=(6, 6))
    assert stiffness_cdr(stiffness) == ser(
        multiarray(stiffness.reshape(-1), [('row', 6, 36), ('col', 6, 6)]))
    for label in ('', 'a', 'abc', 'abcdefgh'):
        for n in (0, 1, 5):
            assert float64_multiarray_cdr(np.arange(n, dtype=float), [(label, n, n)], 2) == \
                ser(multiarray(np.arange(n, dtype=float), [(label, n, n)], 2))
    for frame in ('', 'o', 'object', 'grasp_frame'):
        for count in (0, 1, 3):
            pos, quat = rng.normal(size=(count, 3)), rng.normal(size=(count, 4))
            stamp = T0 + int(rng.integers(0, 10**9))
            assert pose_array_cdr(stamp, frame, pos, quat) == ser(
                pose_array(stamp, frame, pos, quat))
            values = np.hstack([pos, quat]).reshape(-1).tolist()
            assert pose_array_cdr_values(stamp, frame, values) == ser(
                pose_array(stamp, frame, pos, quat))


def test_node_import_chain_does_not_import_the_bag_package():
    """The live node needs the CDR module only: its start-up must not import bag/ (rosbags)."""
    pytest.importorskip('rclpy')
    code = ('import json, sys\n'
            'import grasp_stiffness_ros.ros.node\n'
            'print(json.dumps(sorted(m for m in sys.modules '
            "if m.startswith('grasp_stiffness_ros'))))\n")
    root = str(Path(grasp_stiffness_ros.__file__).resolve().parents[1])   # this checkout
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        p for p in (root, os.environ.get('PYTHONPATH')) if p))
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            env=env, timeout=120, check=True)
    loaded = json.loads(result.stdout.strip().splitlines()[-1])
    assert 'grasp_stiffness_ros.ros.node' in loaded and 'grasp_stiffness_ros.cdr' in loaded
    assert [m for m in loaded if m.split('.')[:2] == ['grasp_stiffness_ros', 'bag']] == []
