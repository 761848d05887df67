# cooptraj_msgs/msg/RawBytes: a run of bytes of a raw sensor byte stream (GNSS/INS
# receiver output), as CoopTraj's edge agent records it.
#
# header.stamp:    time the host received the bytes; 0 sec 0 nanosec = no receive time known
#                  (the bytes came from a plain file).
# header.frame_id: the sub-stream the bytes belong to, as a decimal number (one per TCP
#                  connection / UDP peer of a capture; "0" otherwise).
std_msgs/Header header

# The bytes, in stream order.
uint8[] data
