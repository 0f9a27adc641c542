# Patches fastddsgen 2.3's FleetMsgsPubSubTypes.cxx so that a key longer than its
# IDL bound is hashed instead of aborting the process. As generated, getKey()
# serializes the key into a fixed buffer of the key's bound (255 bytes for an
# unbounded string id): an AgentInfo or AgentState whose id was 256 bytes or longer
# threw NotEnoughMemoryException out of Fast DDS's key handling, and a daemon that
# received one died (rc 134) before its own id check could refuse it. A long key now
# gets the MD5 of its whole serialization, the hash Fast DDS uses for every key
# longer than 16 bytes, so it is an instance like any other and the daemon refuses
# it by name.
# It also makes every generated deserialize() refuse malformed bytes instead of
# throwing: as generated, it catches only NotEnoughMemoryException, so a payload with
# a bad encapsulation header (any type) or a boolean byte other than 0 or 1
# (AgentStatus.has_pseudo_goal) threw Fast CDR's BadParamException through the
# reader, and the process died (terminate; found by tests/fuzz/fuzz_wire.cpp, inputs in
# tests/fuzz/regressions/wire/). Catching Fast CDR's base exception makes deserialize()
# return false: Fast DDS drops the sample.
# Fails when the generated text changes shape.
# Usage: cmake -DFILE=<FleetMsgsPubSubTypes.cxx> -P long_keys.cmake
file(READ "${FILE}" text)
set(narrow_catch "catch (eprosima::fastcdr::exception::NotEnoughMemoryException& /*exception*/)")
string(FIND "${text}" "${narrow_catch}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "long_keys: '${narrow_catch}' not found in ${FILE}")
endif()
string(REPLACE "${narrow_catch}" "catch (eprosima::fastcdr::exception::Exception& /*exception*/)" text "${text}")
set(call "            p_type->serializeKey(ser);\n")
string(FIND "${text}" "${call}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "long_keys: '${call}' not found in ${FILE}")
endif()
set(guarded
"            try
            {
                p_type->serializeKey(ser);
            }
            catch (eprosima::fastcdr::exception::NotEnoughMemoryException&)
            {
                return fleet_hash_long_key(*p_type, handle);
            }
")
string(REPLACE "${call}" "${guarded}" text "${text}")
set(helper
"#include <fastcdr/exceptions/NotEnoughMemoryException.h>
#include <fastrtps/utils/md5.h>

namespace {
// The MD5 of the whole big-endian key serialization, in a buffer that grows.
template <typename T>
bool fleet_hash_long_key(T& sample, eprosima::fastrtps::rtps::InstanceHandle_t* handle)
{
    eprosima::fastcdr::FastBuffer buffer;
    eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
    sample.serializeKey(ser);
    MD5 md5;
    md5.init();
    md5.update(reinterpret_cast<unsigned char*>(buffer.getBuffer()),
               static_cast<unsigned int>(ser.getSerializedDataLength()));
    md5.finalize();
    for (uint8_t i = 0; i < 16; ++i)
    {
        handle->value[i] = md5.digest[i];
    }
    return true;
}
}  // namespace
")
# After the generated includes: before the first namespace of the file.
string(FIND "${text}" "\nusing SerializedPayload_t" first)
if(first EQUAL -1)
  message(FATAL_ERROR "long_keys: 'using SerializedPayload_t' not found in ${FILE}")
endif()
string(SUBSTRING "${text}" 0 ${first} head)
string(SUBSTRING "${text}" ${first} -1 tail)
file(WRITE "${FILE}" "${head}\n${helper}${tail}")
