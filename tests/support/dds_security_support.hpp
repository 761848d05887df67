#pragma once
// What the DDS Security tests (test_dds_security, its peer process
// dds_security_peer, test_secure_daemons) share: a participant's security
// files in a make-pki.sh folder, and the marked DetectionArrays peers publish.

#include <cstdint>
#include <filesystem>
#include <string>

#include "cooptraj/dds/dds.hpp"
#include "sample_messages.hpp"

namespace cooptraj::testing {

/// A box x coordinate no other traffic carries: its 8 bytes are searched for in a capture of lo.
inline constexpr double kMarkerX = 4321.0987654321;

/// Sample `seq` of a peer that marks its samples with `frame_id` (its role: "agent", "rogue").
inline DetectionArray marked_detections(std::uint32_t seq, const std::string& frame_id) {
  DetectionArray m = sample_detection_array(seq);
  m.header.frame_id = frame_id;
  m.boxes.front().center_x = kMarkerX;
  return m;
}

/// The security files make-pki.sh made in `pki` for participant `name`.
inline dds::SecurityConfig security_for(const std::filesystem::path& pki, const std::string& name) {
  dds::SecurityConfig s;
  s.enabled = true;
  s.identity_ca = pki / "identity_ca.pem";
  s.identity_certificate = pki / name / "cert.pem";
  s.private_key = pki / name / "key.pem";
  s.permissions_ca = pki / "permissions_ca.pem";
  s.governance = pki / "governance.p7s";
  s.permissions = pki / name / "permissions.p7s";
  return s;
}

}  // namespace cooptraj::testing
