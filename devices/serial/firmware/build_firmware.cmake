# Builds the AVR firmware with avr-g++ (run by CTest: cmake -DAVR_GXX=... -P build_firmware.cmake).
# Inputs: AVR_GXX, AVR_OBJCOPY, AVR_SIZE, REPO (repository root), OUT (output directory).
# Fails if a step fails or if the image does not fit the ATmega328P (32 KiB flash minus a
# 512-byte bootloader; 2 KiB RAM, of which at least 640 bytes stay free for the stack).
if(NOT AVR_GXX OR NOT EXISTS "${AVR_GXX}")
  message("avr-g++ not found: firmware build SKIPPED (apt-get install gcc-avr avr-libc binutils-avr)")
  return()
endif()
set(FW ${REPO}/devices/serial/firmware)
set(CODEC ${REPO}/devices/serial/codec)
file(MAKE_DIRECTORY ${OUT})
set(ELF ${OUT}/riasmc_serial_fw.elf)
set(HEX ${OUT}/riasmc_serial_fw.hex)
execute_process(
  COMMAND ${AVR_GXX} -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu++14
          -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections
          -Wall -Wextra -Werror -I${REPO}
          ${FW}/main.cpp ${CODEC}/crc16.cpp ${CODEC}/cobs.cpp ${CODEC}/frame_encoder.cpp
          ${CODEC}/frame_decoder.cpp ${CODEC}/messages.cpp ${CODEC}/device_endpoint.cpp
          -Wl,--gc-sections -o ${ELF}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware: avr-g++ failed (${rc})")
endif()
execute_process(COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${ELF} ${HEX} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware: avr-objcopy failed (${rc})")
endif()
execute_process(COMMAND ${AVR_SIZE} -A ${ELF} OUTPUT_VARIABLE sizes RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware: avr-size failed (${rc})")
endif()
set(text 0)
set(data 0)
set(bss 0)
foreach(section text data bss)
  string(REGEX MATCH "\\.${section}[ \t]+([0-9]+)" _m "${sizes}")
  if(_m)
    set(${section} ${CMAKE_MATCH_1})
  endif()
endforeach()
math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss}")
message("firmware: ${HEX}: flash ${flash} of 32256 bytes, static RAM ${ram} of 2048 bytes")
if(flash GREATER 32256)
  message(FATAL_ERROR "firmware: ${flash} bytes of flash do not fit (32256 available)")
endif()
if(ram GREATER 1408)
  message(FATAL_ERROR "firmware: ${ram} bytes of static RAM leave too little stack (limit 1408)")
endif()
