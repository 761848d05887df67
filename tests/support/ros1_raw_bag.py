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


def nav_sat_fix(k):
    """A sensor_msgs/NavSatFix with seq k, stamped 1700000000 + k s (+250 ns), at 42.5 N 71.25 W."""
    body = struct.pack('<III', k, 1700000000 + k, 250) + s('gps') + struct.pack('<bH', 2, 1)
    body += struct.pack('<ddd', 42.5, -71.25, 12.0) + struct.pack('<9d', *range(9)) + struct.pack('<B', 2)
    return Raw('sensor_msgs/NavSatFix', '2d3a8cd499b9b4a0249fb98fd05cfa48', body)


def records(data):
    """The top-level records of the bag bytes `data` (format 2.0) as (op, header fields, data position,
    data length), in file order."""
    at = data.index(b'\n') + 1
    out = []
    while at < len(data):
        (header_length,) = struct.unpack_from('<I', data, at)
        header = data[at + 4:at + 4 + header_length]
        fields, i = {}, 0
        while i < len(header):
            (n,) = struct.unpack_from('<I', header, i)
            name, _, value = header[i + 4:i + 4 + n].partition(b'=')
            fields[name.decode()] = value
            i += 4 + n
        (data_length,) = struct.unpack_from('<I', data, at + 4 + header_length)
        out.append((fields['op'][0], fields, at + 8 + header_length, data_length))
        at += 8 + header_length + data_length
    return out
