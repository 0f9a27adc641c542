# Sourced by the scripts that run DDS processes inside network namespaces of their
# own (netfault.sh, multicast-starts.sh): the check every such process goes through
# before it starts, so that no packet of a test leaves for the host's interfaces.
#   netns_guard TOOL NS LINK...   exits 70 unless this shell is in namespace NS and
#                                 NS holds exactly the interfaces LINK... (any order)
netns_guard() {
  local tool="$1" ns="$2"
  shift 2
  local here links want
  here="$(ip netns identify $$ 2>/dev/null || true)"
  if [[ "$here" != "$ns" ]]; then
    echo "$tool: refusing to start a process outside network namespace $ns (in '${here:-the host}')" >&2
    exit 70
  fi
  links="$(ip -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' | sort | tr '\n' ' ')"
  want="$(printf '%s\n' "$@" | sort | tr '\n' ' ')"
  if [[ "$links" != "$want" ]]; then
    echo "$tool: namespace $ns has interfaces '$links'; expected only '$want'" >&2
    exit 70
  fi
}
