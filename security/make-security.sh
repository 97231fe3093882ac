#!/usr/bin/env bash
# Makes the DDS Security files of one network, for `--secure DIR` on every program:
#   security/make-security.sh --graph grid:5x5 --out DIR [--stream-protection NONE|SIGN|ENCRYPT]
#                             [--dsr-sim PATH] [--force]
# DIR/ca.cert.pem                  the CA (ECDSA prime256v1): identity CA and permissions CA
# DIR/governance.xml, .smime       authentication required, read and write access control on
#                                  every topic dsr/*; discovery, liveliness and the control topics
#                                  encrypted; the streams (states, source, records) as
#                                  --stream-protection says: NONE (the default: access control
#                                  only, data sharing on one host), SIGN (every sample
#                                  authenticated) or ENCRYPT (also confidential), which cost a
#                                  key derivation for every sample received
# DIR/<p>/cert.pem, key.pem        one identity per process p: agent-1..agent-n, source, monitor
#                                  (O=dsr, CN=<p>; the source and the monitor also OU=replier K,
#                                  so that the agents start every handshake with them)
# DIR/<p>/permissions.xml, .smime  what p may publish and subscribe to; everything else is denied
# DIR/private/ca.key.pem           the CA's key: only needed to sign more documents, keep it apart
# The agents' permissions follow the graph: agent I publishes only its own state and subscribes
# only to its in-neighbours' states and, when pinned, the source. The graph is read by dsr-sim
# (--graph takes the programs' syntax). Everything is built in DIR.partial and renamed at the end,
# so a failed run leaves no DIR behind.
set -euo pipefail
export LC_ALL=C  # sort and compare the keys' hex digits byte by byte

me=${BASH_SOURCE[0]##*/}
here=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)  # through links: where the script is
# dsr-sim of the source tree's build/; the installed copy (bin/dsr-make-security, written by
# cmake/install.cmake) says installed=1 and takes the dsr-sim beside it.
installed=0  # rewritten by the install
graph="" out="" force=0 streams=NONE
if [ "$installed" = 1 ]; then sim="${DSR_SIM:-$here/dsr-sim}"; else sim="${DSR_SIM:-$(dirname "$here")/build/sim/dsr-sim}"; fi
die() { echo "$me: $*" >&2; exit 2; }

while [ $# -gt 0 ]; do
  case "$1" in
    --graph) [ $# -ge 2 ] || die "--graph needs a value"; graph="$2"; shift 2 ;;
    --out) [ $# -ge 2 ] || die "--out needs a directory"; out="$2"; shift 2 ;;
    --dsr-sim) [ $# -ge 2 ] || die "--dsr-sim needs a path"; sim="$2"; shift 2 ;;
    --stream-protection) [ $# -ge 2 ] || die "--stream-protection needs NONE, SIGN or ENCRYPT"
      streams=$(tr '[:lower:]' '[:upper:]' <<<"$2")
      case "$streams" in NONE|SIGN|ENCRYPT) ;; *) die "--stream-protection: NONE, SIGN or ENCRYPT, not '$2'" ;; esac
      shift 2 ;;
    --force) force=1; shift ;;
    -h|--help) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[ -n "$graph" ] || die "--graph is required (grid:RxC or a graph file)"
[ -n "$out" ] || die "--out DIR is required"
out="${out%/}"
[ -x "$sim" ] || die "dsr-sim not found at $sim: build it or pass --dsr-sim PATH"
command -v openssl >/dev/null || die "openssl not found: scripts/install-deps.sh installs it"
if [ -e "$out" ] && [ "$force" = 0 ]; then die "$out exists: remove it or pass --force"; fi

# "I: j k ... [source]" per agent; dsr-sim prints its own one-line error on a bad graph.
neighbours=$("$sim" --graph "$graph" --print-neighbours 2>&1) || die "${neighbours##*$'\n'}"

partial="$out.partial"
rm -rf "$partial"
mkdir -p "$partial/private"
chmod 700 "$partial/private"
log="$partial/openssl.log"
trap 'rm -rf "$partial"' EXIT
# openssl talks a lot: keep it in a log and show only its last line when it fails.
ssl() {
  openssl "$@" >>"$log" 2>&1 || die "openssl $1 failed: $(tail -n 1 "$log")"
}

# Validity: certificates for ten years, permissions from 2020 to 2099 (the documents are
# re-made with the certificates anyway). Fast DDS compares these dates with its clock.
days=3650
not_before=2020-01-01T00:00:00
not_after=2099-12-31T23:59:59

ca_key="$partial/private/ca.key.pem"
ca_cert="$partial/ca.cert.pem"
ssl ecparam -name prime256v1 -genkey -noout -out "$ca_key"
ssl req -new -x509 -sha256 -key "$ca_key" -out "$ca_cert" -days "$days" -subj "/O=dsr/CN=dsr CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature"

# Fast DDS needs S/MIME signed by the permissions CA, with the document as text.
sign() { ssl smime -sign -text -in "$1" -out "$2" -signer "$ca_cert" -inkey "$ca_key"; }

# make_identity <process> [<subject>]: a key and a certificate signed by the CA.
make_identity() {
  local name="$1" dir="$partial/$1" subject="${2:-/O=dsr/CN=$1}"
  mkdir -p "$dir"
  ssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem"
  chmod 600 "$dir/key.pem"
  ssl req -new -sha256 -key "$dir/key.pem" -out "$dir/req.pem" -subj "$subject"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$dir/ext.cnf"
  ssl x509 -req -sha256 -in "$dir/req.pem" -CA "$ca_cert" -CAkey "$ca_key" -CAcreateserial \
    -out "$dir/cert.pem" -days "$days" -extfile "$dir/ext.cnf"
  rm -f "$dir/req.pem" "$dir/ext.cnf"
}

topics() {  # <topic> lines for run-id wildcards: topics state/1 record -> dsr/*/state/1 ...
  local t
  for t in "$@"; do printf '            <topic>dsr/*/%s</topic>\n' "$t"; done
}

# Who starts a handshake. Fast DDS 2.9 makes the participant with the lower key of a pair send
# the handshake request, and that one keeps its final message in a history of at most 100 for as
# long as the other lives; the key starts with 47 bits of the SHA-256 of the certificate's subject
# (the DER of the X.509 name). A hub (the source, the monitor) that started the handshakes of more
# than 100 agents could not finish them, so its subject carries an OU chosen to sort its key above
# every agent's: the agents then start, and a hub keeps nothing once a handshake is done.
# The keys are compared as text of hex digits, byte by byte (LC_ALL=C below).

# The DER of /O=dsr/CN=<cn>[/OU=<ou>] (UTF8String values, as openssl req encodes them) in hex,
# in $der_hex: built without a fork, as the hubs' subjects are searched among thousands.
der_element() {  # der_element <tag hex> <content hex>: appends one element to $element
  local length=$((${#2} / 2))
  [ "$length" -lt 128 ] || die "subject part too long: $2"
  printf -v element '%s%02x%s' "$1" "$length" "$2"
}
rdn_hex() {  # rdn_hex <oid hex> <ASCII value>: appends the relative name to $der_hex
  local value="" i c element
  for ((i = 0; i < ${#2}; i++)); do printf -v c '%02x' "'${2:i:1}"; value+=$c; done
  der_element 0c "$value"; value=$element
  der_element 06 "$1"; der_element 30 "$element$value"
  der_element 31 "$element"; der_hex+=$element
}
name_der_hex() {  # name_der_hex <cn> [<ou>]
  local element
  der_hex=""
  rdn_hex 55040a dsr; rdn_hex 550403 "$1"
  [ $# -lt 2 ] || rdn_hex 55040b "$2"
  der_element 30 "$der_hex"; der_hex=$element
}
# keys_of <file>...: "<key> <file>" per file of DER, the key as 12 hex digits comparable as text.
keys_of() {
  openssl dgst -sha256 -r "$@" | while read -r digest file; do echo "${digest:0:12} ${file#\*}"; done
}
write_der() {  # write_der <file>: $der_hex as bytes
  local escaped="" i
  for ((i = 0; i < ${#der_hex}; i += 2)); do escaped+="\\x${der_hex:i:2}"; done
  printf '%b' "$escaped" >"$1"
}
# The subject of a certificate as Fast DDS hashes it: the sixth element of the tbsCertificate
# (version, serial, signature, issuer, validity, subject), written to <file>.
subject_der_of_cert() {  # subject_der_of_cert <cert.pem> <file>
  local line
  ssl x509 -in "$1" -outform DER -out "$2.cert"
  line=$(openssl asn1parse -inform DER -in "$2.cert" | grep -E 'd=2 +hl= *[0-9]+ +l= *[0-9]+ +cons: SEQUENCE' | sed -n 4p)
  [[ "$line" =~ ^\ *([0-9]+):d=2\ +hl=\ *([0-9]+)\ +l=\ *([0-9]+) ]] || die "cannot find the subject of $1"
  tail -c +$((BASH_REMATCH[1] + 1)) "$2.cert" | head -c $((BASH_REMATCH[2] + BASH_REMATCH[3])) >"$2"
  rm -f "$2.cert"
}
# The highest key of the agents <id>..., from their names; checked on the first one's
# certificate (an openssl.cnf that encoded subjects otherwise would break the prediction).
highest_agent_key() {  # highest_agent_key <id>...
  local dir="$partial/keys" id
  mkdir -p "$dir"
  for id in "$@"; do name_der_hex "agent-$id"; write_der "$dir/agent-$id"; done
  subject_der_of_cert "$partial/agent-$1/cert.pem" "$dir/cert"
  cmp -s "$dir/agent-$1" "$dir/cert" ||
    die "agent-$1's certificate does not encode its subject as UTF8String (openssl.cnf's string_mask?)"
  rm -f "$dir/cert"
  keys_of "$dir"/agent-* | sort | tail -n 1 | cut -d' ' -f1
  rm -rf "$dir"
}
# hub_subject <name> <key>: /O=dsr/CN=<name>/OU=replier <k> for the first k whose key sorts above
# <key>, tried 256 at a time (one openssl for each batch).
hub_subject() {
  local dir="$partial/keys" first k found
  mkdir -p "$dir"
  for ((first = 0; first < 65536; first += 256)); do
    for ((k = first; k < first + 256; k++)); do name_der_hex "$1" "replier $k"; write_der "$dir/$k"; done
    found=$(keys_of "$dir"/* | awk -v key="$2" '($1 "") > (key "") { n = $2; sub(".*/", "", n); print n }' | sort -n | head -n 1)
    rm -f "$dir"/*
    if [ -n "$found" ]; then rm -rf "$dir"; echo "/O=dsr/CN=$1/OU=replier $found"; return; fi
  done
  die "no subject for $1 sorts above key $2"
}

# permissions <process> "<published suffixes>" "<subscribed suffixes>"
permissions() {
  local name="$1" subject
  subject=$(openssl x509 -in "$partial/$name/cert.pem" -noout -subject -nameopt RFC2253 2>>"$log") ||
    die "openssl x509 failed: $(tail -n 1 "$log")"
  subject="${subject#subject=}"
  # shellcheck disable=SC2086  # the suffix lists are word lists on purpose
  cat >"$partial/$name/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
$(topics $2)
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics $3)
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$partial/$name/permissions.xml" "$partial/$name/permissions.smime"
}

# One topic rule: authenticated participants only, read and write access control always;
# metadata protection (SIGN or ENCRYPT) covers the whole DATA submessage, the payload with it, so
# payload protection would only decode each sample a second time. The first rule that matches a
# topic is the one used.
topic_rule() {  # <expression> <metadata protection kind>
  cat <<XML
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
XML
}

# rtps_protection_kind NONE: protecting the whole RTPS message as well as its submessages costs
# Fast DDS 2.9 one more key derivation per datagram received (docs/faults-and-security.md#its-cost).
cat >"$partial/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
$(topic_rule 'dsr/*/state/*' "$streams")
$(topic_rule 'dsr/*/source' "$streams")
$(topic_rule 'dsr/*/record' "$streams")
$(topic_rule 'dsr/*' ENCRYPT)
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$partial/governance.xml" "$partial/governance.smime"

# The topics each program really opens (agent/, source/, monitor/ and dds/src/run_control.cpp).
pinned=() agents=()
while IFS= read -r line; do
  id="${line%%:*}"
  [[ "$id" =~ ^[0-9]+$ ]] || die "unexpected line from dsr-sim --print-neighbours: '$line'"
  subscribe="control/down monitor custody"
  for from in ${line#*:}; do
    if [ "$from" = source ]; then subscribe+=" source"; pinned+=("$id"); else subscribe+=" state/$from"; fi
  done
  make_identity "agent-$id"
  agents+=("$id")
  # custody: what it holds of a lost in-neighbour, and (--resume) what the others hold of it.
  permissions "agent-$id" "state/$id record report control/up custody" "$subscribe"
done <<<"$neighbours"
[ ${#pinned[@]} -gt 0 ] || die "no agent of $graph is pinned to the source"

# The hubs' subjects, found from the agents' keys and checked on the hubs' certificates.
agent_key=$(highest_agent_key "${agents[@]}") || exit 2
make_hub_identity() {
  local subject
  subject=$(hub_subject "$1" "$agent_key") || exit 2
  make_identity "$1" "$subject"
  subject_der_of_cert "$partial/$1/cert.pem" "$partial/$1.der"
  [[ "$(keys_of "$partial/$1.der" | cut -d' ' -f1)" > "$agent_key" ]] ||
    die "the $1's certificate does not sort above the agents' (openssl.cnf's string_mask?)"
  rm -f "$partial/$1.der"
}
make_hub_identity source
source_reads="control/up monitor"
for id in "${pinned[@]}"; do source_reads+=" state/$id"; done
permissions source "source record control/down custody" "$source_reads"

make_hub_identity monitor
permissions monitor "control/up monitor" "record report control/down"

rm -f "$log" "$partial/ca.cert.srl"
trap - EXIT
if [ -e "$out" ]; then
  rm -rf "$out.old"
  mv "$out" "$out.old"
  mv "$partial" "$out"
  rm -rf "$out.old"
else
  mv "$partial" "$out"
fi
echo "$me: $(wc -l <<<"$neighbours") agents, the source and the monitor; streams $streams; files in $out"
