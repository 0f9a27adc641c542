# Patches fastddsgen 2.3's FleetMsgsTypeObject.cxx so that registerFleetMsgsTypes()
# registers the types once per process. As generated, every constructor of every
# message type (Vector2 included) calls it, and it adds all 16 type objects to Fast
# DDS's factory under its mutex each time: in the daemon with 200 agents that was
# two thirds of a tick (perf, docs/performance.md). Registration is idempotent, so
# doing it once is the same. Fails when the generated text changes shape.
# Usage: cmake -DFILE=<FleetMsgsTypeObject.cxx> -P register_types_once.cmake
file(READ "${FILE}" text)
set(signature "void registerFleetMsgsTypes()\n{")
string(FIND "${text}" "${signature}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "register_types_once: '${signature}' not found in ${FILE}")
endif()
set(replacement
"static void registerFleetMsgsTypesOnce();
void registerFleetMsgsTypes()
{
    static std::once_flag once;
    std::call_once(once, registerFleetMsgsTypesOnce);
}

static void registerFleetMsgsTypesOnce()
{")
string(REPLACE "${signature}" "${replacement}" text "${text}")
file(WRITE "${FILE}" "#include <mutex>\n${text}")
