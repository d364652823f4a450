"""
Bag tools: read rosbag2 bags fast, replay them over DDS, write the analyzer's results.mcap.

* :mod:`.reader` -- :class:`BagSource` (any rosbag2 bag: directory with metadata.yaml, bare
  ``.mcap`` or ``.db3``), :func:`read_wrenches` (WrenchStamped topics into numpy arrays; a direct
  MCAP + vectorised CDR fast path, rosbags elsewhere).
* :mod:`.mcapfile` -- MCAP framing (the CDR codecs are :mod:`grasp_stiffness_ros.cdr`).
* :mod:`.replay` -- ``grasp-stiffness replay``: publish a bag's serialized messages, timed.
* :mod:`.results` -- :class:`ResultsWriter` for ``results.mcap``.
* :mod:`.errors` -- :class:`BagError`, :class:`BagTruncatedError`, :class:`BagTopicError`.

Importing this package needs numpy and pyyaml only; rosbags, zstandard/lz4 and rclpy are
imported when used.
"""
from __future__ import annotations

from .errors import BagError, BagTopicError, BagTruncatedError
from .reader import BagSource, read_wrenches
from .records import TopicWrenches, WrenchRecords

__all__ = ['BagError', 'BagSource', 'BagTopicError', 'BagTruncatedError', 'TopicWrenches',
           'WrenchRecords', 'read_wrenches']
