#!/usr/bin/env bash
# Makes a test PKI for DDS Security (OMG DDS Security 1.1 builtin plugins:
# PKI-DH authentication, Access-Permissions, AES-GCM-GMAC):
#   OUTDIR/identity_ca.pem            identity CA certificate (ECDSA P-256), key in identity_ca_key.pem
#   OUTDIR/permissions_ca.pem         permissions CA certificate (ECDSA P-256), key in permissions_ca_key.pem
#   OUTDIR/governance.xml / .p7s      domain rules, signed (S/MIME) by the permissions CA
#   OUTDIR/<name>/cert.pem, key.pem   one identity per participant, signed by the identity CA
#   OUTDIR/<name>/permissions.xml / .p7s   what <name> may publish and subscribe, signed
# Participants: "server" (the fusion server), each agent of --agents, each
# observer of --observers (subscribes to everything, publishes nothing: live
# views, recorders). The CAs' keys stay in OUTDIR: for a test set-up only; a
# real deployment signs with its own CAs (README "DDS", Security).
#
# Usage: make-pki.sh OUTDIR [--agents a,b,...] [--observers o,...] [--days N]
set -euo pipefail

usage() { echo "usage: $0 OUTDIR [--agents a,b,...] [--observers o,...] [--days N]" >&2; exit 2; }

[[ $# -ge 1 ]] || usage
out=$1; shift
agents="agent1"
observers=""
days=3650
while [[ $# -gt 0 ]]; do
  case $1 in
    --agents) [[ $# -ge 2 ]] || usage; agents=$2; shift 2 ;;
    --observers) [[ $# -ge 2 ]] || usage; observers=$2; shift 2 ;;
    --days) [[ $# -ge 2 ]] || usage; days=$2; shift 2 ;;
    *) usage ;;
  esac
done
command -v openssl >/dev/null || { echo "$0: openssl not found" >&2; exit 1; }
name_ok() { [[ $1 =~ ^[A-Za-z0-9_.-]+$ ]]; }
IFS=, read -r -a agent_list <<<"$agents"
IFS=, read -r -a observer_list <<<"$observers"
for n in "${agent_list[@]}" "${observer_list[@]}"; do
  name_ok "$n" || { echo "$0: participant name '$n' must be letters, digits, '_', '.', '-'" >&2; exit 2; }
  [[ $n != server ]] || { echo "$0: 'server' is the fusion server's name" >&2; exit 2; }
done

mkdir -p "$out"
cd "$out"
umask 077

# Subject of a participant's certificate; its permissions grant names the same DN
# in RFC 2253 order (most specific first, no spaces): the spelling both vendors
# match (Fast DDS 2.9 matches no other: "C=DE, O=..., CN=..." is refused).
subject() { echo "/C=DE/O=CoopTraj/CN=$1"; }
subject_dn() { echo "CN=$1,O=CoopTraj,C=DE"; }

make_ca() {  # name
  openssl ecparam -name prime256v1 -genkey -noout -out "$1_key.pem"
  openssl req -new -x509 -sha256 -days "$days" -key "$1_key.pem" -out "$1.pem" \
    -subj "/C=DE/O=CoopTraj/CN=CoopTraj $1" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,digitalSignature,keyCertSign,cRLSign"
}
make_ca identity_ca
make_ca permissions_ca

sign() {  # xml -> p7s, by the permissions CA
  openssl smime -sign -text -in "$1" -out "${1%.xml}.p7s" \
    -signer permissions_ca.pem -inkey permissions_ca_key.pem
}

# Every domain a participant may join: 0..230 (the project allows up to 232, but
# Cyclone DDS 0.10's access-control plugin refuses a domain id above 230 here).
domains='<domains><id_range><min>0</min><max>230</max></id_range></domains>'
# Valid from a day ago: a peer whose clock is a little behind accepts them too.
now=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
until=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

# Governance: only authenticated participants join; discovery and liveliness
# encrypted, every RTPS message signed, every topic's data encrypted and its
# readers and writers checked against the permissions.
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign governance.xml

# <topic> lines for names, plain and with ROS 2's "rt/" prefix (dds.ros2_naming).
topics() {
  local t
  for t in "$@"; do printf '            <topic>%s</topic>\n            <topic>rt/%s</topic>\n' "$t" "$t"; done
}
agent_publishes=(cooptraj/detections cooptraj/ego_state cooptraj/vehicle_state cooptraj/agent_status
                 cooptraj/camera/image)
server_publishes=(cooptraj/tracks cooptraj/agent_status)  # the server reports its own AgentStatus too

# permissions <name> <publish block> <subscribe block>
permissions() {
  local name=$1 pub=$2 sub=$3
  cat > "$name/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$(subject_dn "$name")</subject_name>
      <validity><not_before>$now</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        $domains
${pub:+$pub
}${sub:+$sub
}      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$name/permissions.xml"
}
block() {  # publish|subscribe topic...
  local kind=$1; shift
  printf '        <%s>\n          <topics>\n%s\n          </topics>\n        </%s>\n' "$kind" "$(topics "$@")" "$kind"
}

participant() {  # name publish-block subscribe-block
  local name=$1
  mkdir -p "$name"
  openssl ecparam -name prime256v1 -genkey -noout -out "$name/key.pem"
  openssl req -new -sha256 -key "$name/key.pem" -subj "$(subject "$name")" -out "$name/cert.csr"
  openssl x509 -req -sha256 -days "$days" -in "$name/cert.csr" -CA identity_ca.pem -CAkey identity_ca_key.pem \
    -CAcreateserial -out "$name/cert.pem" 2>/dev/null
  rm "$name/cert.csr"
  permissions "$name" "$2" "$3"
}

participant server "$(block publish "${server_publishes[@]}")" "$(block subscribe "${agent_publishes[@]}")"
for a in "${agent_list[@]}"; do
  participant "$a" "$(block publish "${agent_publishes[@]}")" "$(block subscribe "${server_publishes[@]}")"
done
for o in "${observer_list[@]}"; do
  participant "$o" "" "$(block subscribe "${agent_publishes[@]}" "${server_publishes[@]}")"
done
rm -f identity_ca.srl
echo "DDS Security PKI in $(pwd): server${agents:+, $agents}${observers:+, observers $observers}"
