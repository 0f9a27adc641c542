#!/usr/bin/env bash
# Makes a fleet's DDS Security credentials (docs/security.md) with openssl:
#   OUT/identity_ca.pem, OUT/permissions_ca.pem   the two CA certificates (ECDSA P-256)
#   OUT/governance.xml, OUT/governance.p7s        the domain's rules, signed by the permissions CA
#   OUT/identities/NAME/{cert.pem,key.pem,permissions.xml,permissions.p7s}
#   OUT/private/                                  the CAs' keys and databases: keep them off the fleet
# Identities: "daemon"; "daemon-NAME" per further daemon (a standby: --daemons standby
# gives "daemon-standby"); "agent-ID" per agent; "swarm-J" per swarm process (the agents the
# launcher gives it: [J N / K, (J + 1) N / K) of the scenario's, in order); "operator-NAME"
# per operator tool (fleet_launch's recorder uses "operator-launcher").
#
# The web view (not covered by DDS Security; docs/operations.md, "HTTPS and operators"):
# --web "HOST..." also makes OUT/web_ca.pem (a CA of its own, for browsers to trust),
# OUT/web/cert.pem and OUT/web/key.pem for HTTPS on localhost, 127.0.0.1, ::1 and the
# HOSTs given (names or addresses; "" for none), and OUT/web/tokens: a token per operator
# ("NAME TOKEN" lines, for fleet_daemon --http-tokens; existing lines are kept).
#
# Run again on the same OUT to add identities (the CAs are kept) or, with --renew, to
# re-issue them (rotation). Permissions: agent-ID may publish its own info and state and read
# its own commands, in the partition "agent/ID", and read the world; only the daemons may
# publish commands and the world (and read the other daemons' diagnostics, statuses and
# commands, to stand by); operators may send goals and read states and statuses.
#
# Usage: make-fleet-pki.sh OUT [--scenario FILE] [--agents "ID..."] [--swarms K]
#          [--operators "NAME..."] [--daemons "NAME..."] [--days N] [--renew] [--expired NAME] [--domains MIN-MAX]
#          [--web "HOST..."]
set -euo pipefail

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit "${1:-2}"; }
die() { echo "make-fleet-pki: $*" >&2; exit 1; }

[ $# -ge 1 ] || usage
case "$1" in -h|--help) usage 0 ;; esac
OUT="$1"; shift
AGENTS=() OPERATORS=(launcher) DAEMONS=() SWARMS=0 DAYS=365 RENEW=0 EXPIRED=() DOMAIN_MIN=0 DOMAIN_MAX=232 SCENARIO=""
WEB=0 WEB_HOSTS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) SCENARIO="$2"; shift 2 ;;
    --agents) read -r -a more <<<"$2"; AGENTS+=("${more[@]}"); shift 2 ;;
    --swarms) SWARMS="$2"; shift 2 ;;
    --operators) read -r -a more <<<"$2"; OPERATORS+=("${more[@]}"); shift 2 ;;
    --daemons) read -r -a more <<<"$2"; DAEMONS+=("${more[@]}"); shift 2 ;;
    --days) DAYS="$2"; shift 2 ;;
    --renew) RENEW=1; shift ;;
    --expired) EXPIRED+=("$2"); shift 2 ;;
    --domains) DOMAIN_MIN="${2%-*}"; DOMAIN_MAX="${2#*-}"; shift 2 ;;
    --web) WEB=1; read -r -a more <<<"$2" || true; WEB_HOSTS+=("${more[@]}"); shift 2 ;;
    -h|--help) usage 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
command -v openssl >/dev/null || die "openssl not found (Debian package 'openssl'; deploy/install-deps.sh installs it)"
[[ "$DAYS" =~ ^[0-9]+$ && "$DAYS" -ge 1 ]] || die "--days must be a positive integer, got '$DAYS'"
[[ "$SWARMS" =~ ^[0-9]+$ ]] || die "--swarms must be a non-negative integer, got '$SWARMS'"

if [ -n "$SCENARIO" ]; then
  [ -f "$SCENARIO" ] || die "scenario '$SCENARIO' not found"
  tool="$(dirname "$0")/../../build/bin/fleet_scenario"
  command -v fleet_scenario >/dev/null && tool=fleet_scenario
  [ -x "$tool" ] || command -v "$tool" >/dev/null || die "fleet_scenario not built (deploy/build.sh) to read $SCENARIO's agent ids"
  mapfile -t from_file < <("$tool" ids "$SCENARIO") || die "cannot read agent ids from $SCENARIO"
  AGENTS+=("${from_file[@]}")
fi
# Ids become certificate names and DDS partition names, where *, ? and [ ] are wildcards.
for id in "${AGENTS[@]}" "${OPERATORS[@]}" "${DAEMONS[@]}"; do
  [[ "$id" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] ||
    die "id '$id' cannot be secured: use 1-64 characters of A-Z a-z 0-9 _ . - (no DDS partition wildcards)"
done

mkdir -p "$OUT/private" "$OUT/identities"
OUT="$(cd "$OUT" && pwd)"
chmod 700 "$OUT/private"
ORG="spgp-fleet"

# A CA: key, self-signed certificate, and an `openssl ca` database to issue with dates.
make_ca() {
  local kind="$1" dir="$OUT/private/$1_ca"
  [ -f "$OUT/$kind"_ca.pem ] && return 0
  mkdir -p "$dir"
  : >"$dir/index.txt"
  echo 1000 >"$dir/serial"
  cat >"$dir/ca.cnf" <<EOF
[ ca ]
default_ca = fleet
[ fleet ]
dir = $dir
database = \$dir/index.txt
serial = \$dir/serial
new_certs_dir = \$dir
certificate = $OUT/${kind}_ca.pem
private_key = \$dir/key.pem
default_md = sha256
policy = anything
unique_subject = no
copy_extensions = none
x509_extensions = leaf
[ anything ]
organizationName = supplied
commonName = supplied
[ leaf ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
[ req ]
distinguished_name = dn
[ dn ]
[ ca_ext ]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
EOF
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  openssl req -x509 -new -key "$dir/key.pem" -sha256 -days $((DAYS * 5)) -config "$dir/ca.cnf" \
    -extensions ca_ext -subj "/O=$ORG/CN=fleet $kind CA" -out "$OUT/${kind}_ca.pem" 2>/dev/null
  echo "made the $kind CA: $OUT/${kind}_ca.pem"
}

xml_time() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }
asn1_time() { date -u -d "$1" +%Y%m%d%H%M%SZ; }

sign_p7s() {  # the form Fast DDS reads: S/MIME, text mode, signed by the permissions CA
  openssl smime -sign -text -in "$1" -out "$2" -signer "$OUT/permissions_ca.pem" \
    -inkey "$OUT/private/permissions_ca/key.pem" 2>/dev/null
}

governance() {
  cat >"$OUT/governance.xml" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- The fleet's domains: no unauthenticated participant, discovery and liveliness
     encrypted, every topic access-controlled and encrypted. Each DATA submessage is
     encrypted whole, its payload inside (metadata_protection_kind); the payload is not
     encrypted a second time (data_protection_kind NONE): Fast DDS 2.9 derives a session
     key per received payload, which took a secured 200-agent daemon's receive thread
     whole (docs/security.md, "Costs"). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign_p7s "$OUT/governance.xml" "$OUT/governance.p7s"
}

# <publish>/<subscribe> of one topic list in one partition list.
rule() {  # rule publish|subscribe "topics" "partitions"
  local t p
  echo "        <$1>"
  echo "          <topics>"
  for t in $2; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
  echo "          <partitions>"
  for p in $3; do
    if [ "$p" = "-" ]; then echo "            <partition></partition>"; else echo "            <partition>$p</partition>"; fi
  done
  echo "          </partitions>"
  echo "        </$1>"
}

# What each kind of identity may do ("-" is the default, empty partition).
grants() {  # grants NAME
  local name="$1" own=""
  case "$name" in
    daemon|daemon-*)
      rule publish "fleet/world fleet/agent_status fleet/diagnostics fleet/task_reply fleet/task_status" "-"
      rule publish "fleet/agent_command" "agent/*"
      # A standby reads the agents' commands (the commander's plans it certifies against).
      rule subscribe "fleet/agent_info fleet/agent_state fleet/agent_command" "agent/*"
      # ... and the other daemons' diagnostics (who commands) and statuses (their goals).
      rule subscribe "fleet/goal_request fleet/task_request fleet/diagnostics fleet/agent_status" "-" ;;
    agent-*|swarm-*)
      for id in $(cat "$OUT/identities/$name/agent_ids"); do own+=" agent/$id"; done
      rule publish "fleet/agent_info fleet/agent_state" "$own"
      rule subscribe "fleet/agent_command" "$own"
      rule subscribe "fleet/world" "-" ;;
    operator-*)
      rule publish "fleet/goal_request fleet/task_request" "-"
      rule subscribe "fleet/world fleet/agent_status fleet/diagnostics fleet/task_reply fleet/task_status" "-"
      rule subscribe "fleet/agent_info fleet/agent_state" "agent/*" ;;
  esac
}

identity() {  # identity NAME [agent ids...]
  local name="$1" dir="$OUT/identities/$1"; shift
  local expired=0 e
  for e in "${EXPIRED[@]}"; do [ "$e" = "$name" ] && expired=1; done
  if [ -f "$dir/cert.pem" ] && [ "$RENEW" = 0 ] && [ "$expired" = 0 ]; then return 0; fi
  mkdir -p "$dir"
  printf '%s\n' "$@" >"$dir/agent_ids"
  local start end
  if [ "$expired" = 1 ]; then start="$(asn1_time '2 days ago')" end="$(asn1_time '1 day ago')"
  else start="$(asn1_time '1 hour ago')" end="$(asn1_time "$DAYS days")"; fi
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/O=$ORG/CN=$name" -out "$dir/req.pem" \
    -config "$OUT/private/identity_ca/ca.cnf" 2>/dev/null
  openssl ca -batch -config "$OUT/private/identity_ca/ca.cnf" -in "$dir/req.pem" -out "$dir/cert.pem" \
    -startdate "$start" -enddate "$end" -notext 2>/dev/null || die "cannot issue the certificate of $name"
  rm -f "$dir/req.pem"
  local nb na
  if [ "$expired" = 1 ]; then nb="$(xml_time '2 days ago')" na="$(xml_time '1 day ago')"
  else nb="$(xml_time '1 hour ago')" na="$(xml_time "$DAYS days")"; fi
  {
    echo '<?xml version="1.0" encoding="utf-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$name\">"
    echo "      <subject_name>CN=$name,O=$ORG</subject_name>"
    echo "      <validity><not_before>$nb</not_before><not_after>$na</not_after></validity>"
    echo '      <allow_rule>'
    echo "        <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>"
    grants "$name"
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } >"$dir/permissions.xml"
  sign_p7s "$dir/permissions.xml" "$dir/permissions.p7s"
  echo "issued $name$([ "$expired" = 1 ] && echo ' (already expired, for tests)')"
}

make_ca identity
make_ca permissions
[ -f "$OUT/governance.p7s" ] && [ "$RENEW" = 0 ] || governance
identity daemon
for d in "${DAEMONS[@]}"; do identity "daemon-$d"; done
for id in "${AGENTS[@]}"; do identity "agent-$id" "$id"; done
for op in "${OPERATORS[@]}"; do identity "operator-$op"; done
n=${#AGENTS[@]}
for ((j = 0; j < SWARMS; ++j)); do
  identity "swarm-$j" "${AGENTS[@]:$((j * n / SWARMS)):$(((j + 1) * n / SWARMS - j * n / SWARMS))}"
done
# The web view's HTTPS certificate: serverAuth, the names browsers check (SAN).
web_certificate() {
  local dir="$OUT/web" san="DNS:localhost,IP:127.0.0.1,IP:::1" h
  for h in "${WEB_HOSTS[@]}"; do
    if [[ "$h" =~ ^[0-9.]+$ || "$h" == *:* ]]; then san+=",IP:$h"
    elif [[ "$h" =~ ^[A-Za-z0-9.-]{1,253}$ ]]; then san+=",DNS:$h"
    else die "--web: '$h' is neither a host name nor an address"; fi
  done
  mkdir -p "$dir"
  if [ -f "$dir/cert.pem" ] && [ "$RENEW" = 0 ]; then return 0; fi
  printf '[ web_leaf ]\nbasicConstraints = critical, CA:FALSE\nkeyUsage = critical, digitalSignature\n%s\n%s\n' \
    "extendedKeyUsage = serverAuth" "subjectAltName = $san" >"$OUT/private/web_ca/web_leaf.cnf"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/O=$ORG/CN=fleet web view" -out "$dir/req.pem" \
    -config "$OUT/private/web_ca/ca.cnf" 2>/dev/null
  openssl ca -batch -config "$OUT/private/web_ca/ca.cnf" -in "$dir/req.pem" -out "$dir/cert.pem" \
    -startdate "$(asn1_time '1 hour ago')" -enddate "$(asn1_time "$DAYS days")" -notext \
    -extfile "$OUT/private/web_ca/web_leaf.cnf" -extensions web_leaf 2>/dev/null ||
    die "cannot issue the web view's certificate"
  rm -f "$dir/req.pem"
  echo "issued the web view's certificate for $san"
}

# One token per operator for the web view; a line deleted revokes that operator's token.
web_tokens() {
  local file="$OUT/web/tokens" op
  [ -f "$file" ] || echo "# fleet_daemon --http-tokens: NAME TOKEN; delete a line to revoke it" >"$file"
  chmod 600 "$file"
  for op in "${OPERATORS[@]}"; do
    grep -q "^$op " "$file" || { echo "$op $(openssl rand -hex 16)" >>"$file"; echo "web token for $op"; }
  done
}

if [ "$WEB" = 1 ]; then
  make_ca web
  web_certificate
  web_tokens
fi
echo "fleet credentials in $OUT (run the programs with --security $OUT; keep $OUT/private elsewhere)"
