# One camera frame, compressed (JPEG); the paper's front/rear cameras.
MessageHeader header
string format                    # "jpeg"
uint32 width                     # [px]
uint32 height                    # [px]
uint8[] data                     # the encoded image
