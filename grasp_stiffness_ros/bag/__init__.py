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
Bag tools: read rosbag2 bags fast, analyze them offline, write the analyzer's results.mcap.

* :mod:`.reader` -- :class:`BagSource` (any rosbag2 bag: directory with metadata.yaml, bare
  ``.mcap`` or ``.db3``), :func:`read_wrenches` (WrenchStamped topics into numpy arrays; a direct
  MCAP + vectorised CDR fast path, rosbags elsewhere).
* :mod:`.mcapread` -- that direct MCAP path (chunk merge, decompression ahead, decoding);
  :mod:`.mcapfile` -- MCAP framing. The CDR codecs are :mod:`grasp_stiffness_ros.cdr`.
* :mod:`.results` -- :class:`ResultsWriter` for ``results.mcap``.
* :mod:`.errors` -- :class:`BagError`, :class:`BagTruncatedError`, :class:`BagTopicError`.

Importing this package needs numpy and pyyaml only; rosbags and zstandard/lz4 are imported
when used. Nothing here imports rclpy (the replay publisher is
:mod:`grasp_stiffness_ros.ros.replay`).
"""
from __future__ import annotations

from .errors import BagError, BagTopicError, BagTruncatedError
from .reader import BagSource, read_wrenches
from .records import TopicWrenches, WrenchRecords

__all__ = ['BagError', 'BagSource', 'BagTopicError', 'BagTruncatedError', 'TopicWrenches',
           'WrenchRecords', 'read_wrenches']
