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
Every bundled bag and every results.mcap carries MCAP CRCs that verify (issue #14, item 10).

Checked independently of the writers: each chunk is decompressed here with ``zstandard`` and its
CRC-32 (``zlib.crc32``) compared with the chunk's ``uncompressed_crc``; the data-section CRC of
DataEnd against the CRC of the bytes before it; the Footer's summary CRC against the summary's
bytes; and the ``mcap`` library's own StreamReader with ``validate_crcs=True`` reads them. A
byte flipped inside a chunk is then caught.
"""
from pathlib import Path
import struct
import zlib

from grasp_stiffness_ros.bag.analyze import analyze
from mcap.data_stream import RecordBuilder
from mcap.reader import make_reader
from mcap.records import Chunk, DataEnd, Footer
from mcap.stream_reader import StreamReader
import pytest
import zstandard

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())
MAGIC = b'\x89MCAP0\r\n'


def check_crcs(path):
    """Check every CRC of an MCAP file; return the number of chunks."""
    data = Path(path).read_bytes()
    assert data[:8] == MAGIC and data[-8:] == MAGIC
    # Footer: opcode, length 20, summary_start, summary_offset_start, summary_crc; then magic.
    footer = len(data) - 8 - 29
    opcode, length, summary_start, _, summary_crc = struct.unpack_from('<BQQQI', data, footer)
    assert (opcode, length) == (0x02, 20)
    assert summary_crc != 0
    assert zlib.crc32(data[summary_start:len(data) - 8 - 4]) == summary_crc
    # DataEnd (opcode 0x0F, 4 bytes) ends the data section, just before the summary.
    opcode, length, data_crc = struct.unpack_from('<BQI', data, summary_start - 13)
    assert (opcode, length) == (0x0F, 4)
    assert data_crc != 0 and zlib.crc32(data[:summary_start - 13]) == data_crc
    chunks = 0
    records = StreamReader(str(path), emit_chunks=True, validate_crcs=True).records
    for record in records:
        if isinstance(record, Chunk):
            assert record.compression == 'zstd'
            raw = zstandard.ZstdDecompressor().decompress(
                record.data, max_output_size=record.uncompressed_size)
            assert len(raw) == record.uncompressed_size
            assert record.uncompressed_crc != 0
            assert zlib.crc32(raw) == record.uncompressed_crc
            chunks += 1
        elif isinstance(record, DataEnd):
            assert record.data_section_crc == data_crc
        elif isinstance(record, Footer):
            assert record.summary_crc == summary_crc
    return chunks


@pytest.mark.parametrize('bag', BAGS, ids=[b.name for b in BAGS])
def test_bundled_bag_chunks_carry_crcs_that_verify(bag):
    (mcap,) = bag.glob('*.mcap')
    assert check_crcs(mcap) >= 2


def test_a_changed_byte_in_a_chunk_is_detected(tmp_path):
    source = next(BAGS[0].glob('*.mcap'))
    data = source.read_bytes()
    with open(source, 'rb') as fh:
        index = make_reader(fh).get_summary().chunk_indexes[0]
    first = next(r for r in StreamReader(str(source), emit_chunks=True).records
                 if isinstance(r, Chunk))
    # The first chunk's records with one byte changed, recompressed, under the original CRC:
    # a chunk that decompresses fine but holds other values.
    raw = bytearray(zstandard.ZstdDecompressor().decompress(
        first.data, max_output_size=first.uncompressed_size))
    raw[len(raw) // 2] ^= 0x40
    builder = RecordBuilder()
    Chunk(compression='zstd', data=zstandard.ZstdCompressor().compress(bytes(raw)),
          message_start_time=first.message_start_time, message_end_time=first.message_end_time,
          uncompressed_crc=first.uncompressed_crc, uncompressed_size=len(raw)).write(builder)
    lo = index.chunk_start_offset
    path = tmp_path / 'changed.mcap'
    path.write_bytes(data[:lo] + builder.end() + data[lo + index.chunk_length:])
    with pytest.raises(Exception, match='(?i)crc'):
        for _ in StreamReader(str(path), validate_crcs=True).records:
            pass


def test_results_mcap_carries_crcs_that_verify(tmp_path):
    bag = ROOT / 'bags' / 'two_finger_pinch'
    _, status = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path, keep_result=False)
    assert status == 0
    assert check_crcs(tmp_path / 'results.mcap') >= 2
