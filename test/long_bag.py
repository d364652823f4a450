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
A long real bag, fast: a bundled bag's wrench messages repeated end to end (test helper).

``long_bag(path, tiles)`` writes a bare ``.mcap`` (profile ros2, the source's schemas and
channels, zstd chunks with CRCs) holding the wrench topics of ``bags/three_finger_hold``
``tiles`` times over, each copy ``PERIOD_NS`` later than the one before: the log times and the
CDR header stamps (``sec`` at bytes 4..8 of the CDR) are shifted, everything else is the
recorded bytes. It analyses with ``bags/three_finger_hold/grasp_monitor.yaml`` into
``tiles * 4000`` samples, long enough to stop ``analyze`` while it writes.
"""
from pathlib import Path
import struct

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / 'bags' / 'three_finger_hold'
PARAMS = SOURCE / 'grasp_monitor.yaml'
#: Samples of one copy, and the time between copies (the source lasts 4 s).
SAMPLES_PER_TILE = 4000
PERIOD_S = 4


def long_bag(path, tiles):
    """Write the long bag to ``path`` (a ``.mcap`` file); return ``path``."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    with open(SOURCE / 'three_finger_hold.mcap', 'rb') as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        wrench = {cid: ch for cid, ch in summary.channels.items() if ch.topic.endswith('/wrench')
                  and not ch.topic.startswith('/ground_truth')}
        messages = [(m.channel_id, m.log_time, m.data)
                    for _, _, m in reader.iter_messages(log_time_order=False)
                    if m.channel_id in wrench]
    path = Path(path)
    with open(path, 'wb') as out:
        writer = Writer(out, enable_crcs=True)
        writer.start(profile='ros2', library='test long_bag')
        schema_ids, channel_ids = {}, {}
        for cid, ch in sorted(wrench.items()):
            schema = summary.schemas[ch.schema_id]
            if schema.id not in schema_ids:
                schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding,
                                                               schema.data)
            channel_ids[cid] = writer.register_channel(ch.topic, ch.message_encoding,
                                                       schema_ids[schema.id], ch.metadata)
        for k in range(tiles):
            shift = k * PERIOD_S
            for cid, log_time, data in messages:
                sec = struct.unpack_from('<i', data, 4)[0]
                patched = data[:4] + struct.pack('<i', sec + shift) + data[8:]
                t = log_time + shift * 1_000_000_000
                writer.add_message(channel_ids[cid], t, patched, t)
        writer.finish()
    return path
