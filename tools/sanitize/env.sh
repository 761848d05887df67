# Runtime options of the sanitizer builds, sourced by `./run test --sanitize`
# (values already in the environment win). Every finding stops the program with
# its stack, so the test fails; the suppression files beside this one hold only
# findings inside uninstrumented system libraries.
# shellcheck shell=bash
sanitize_dir_="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# new_delete_type_mismatch=0: Fast DDS 2.9 (Debian's libfastrtps.so.2.9, not
# built by us) allocates an 88-byte object in StatisticsWriterImpl's constructor
# and RTPSWriter::~RTPSWriter deletes it as a 56-byte one; every Fast DDS writer
# that is deleted reports it (stack wholly inside libfastrtps, from
# PublisherImpl::delete_datawriter). ASan has no per-library suppression for
# this check, so it is off for the whole run.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:print_stacktrace=1:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:new_delete_type_mismatch=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-print_suppressions=0:suppressions=$sanitize_dir_/lsan.supp}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1:suppressions=$sanitize_dir_/ubsan.supp}"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:print_suppressions=0:suppressions=$sanitize_dir_/tsan.supp}"
unset sanitize_dir_

# OpenCV's gPhoto2 video backend: cv::VideoCapture::open tries it for a file
# it cannot open, and gp_camera_autodetect's USB port plugin (libgphoto2_port,
# uninstrumented, dlopen'd and closed again) leaks the device list it builds;
# LeakSanitizer cannot name a module that is gone, so no suppression matches.
# Our programs never open a still camera; the backend stays out of these runs.
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2="${OPENCV_VIDEOIO_PRIORITY_GPHOTO2:-0}"
