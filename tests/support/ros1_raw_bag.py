# Writing ROS 1 bags with python3-rosbag (Debian ships no sensor_msgs for
# Python): messages are hand-serialised bodies under their real type md5.
# Imported by the test scripts ros1_bag_writer.hpp runs; `from ros1_raw_bag
# import *` also brings sys, struct, rosbag and genpy.
import sys, struct, rosbag, genpy


class RawBase:
    _full_text = ''
    _has_header = False
    __slots__ = ['_body']

    def serialize(self, buff):
        buff.write(self._body)


def Raw(t, md5, body):
    """A message of type `t` (md5 `md5`) whose serialised form is `body`."""
    cls = type(t.replace('/', '_'), (RawBase,), {'_type': t, '_md5sum': md5, '__slots__': []})
    m = cls()
    m._body = body
    return m


def s(text):
    """A ROS 1 string: uint32 length, then the bytes."""
    b = text.encode()
    return struct.pack('<I', len(b)) + b
