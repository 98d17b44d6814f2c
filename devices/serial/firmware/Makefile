# Reference firmware for an ATmega328P board (Arduino Uno / Nano, 16 MHz).
#   make                          build riasmc_serial_fw.hex
#   make flash PORT=/dev/ttyACM0  flash it through the Arduino bootloader with avrdude
# Needs: apt-get install gcc-avr avr-libc binutils-avr avrdude
REPO    ?= ../../..
PORT    ?= /dev/ttyACM0
CXX      = avr-g++
OBJCOPY  = avr-objcopy
CODEC    = $(REPO)/devices/serial/codec
SOURCES  = main.cpp $(CODEC)/crc16.cpp $(CODEC)/cobs.cpp $(CODEC)/frame_encoder.cpp \
           $(CODEC)/frame_decoder.cpp $(CODEC)/messages.cpp $(CODEC)/device_endpoint.cpp
CXXFLAGS = -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu++14 -fno-exceptions -fno-rtti \
           -fno-threadsafe-statics -ffunction-sections -fdata-sections -Wall -Wextra -I$(REPO)

riasmc_serial_fw.hex: riasmc_serial_fw.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@
	avr-size --mcu=atmega328p -C $<

riasmc_serial_fw.elf: $(SOURCES) $(wildcard $(CODEC)/*.h)
	$(CXX) $(CXXFLAGS) $(SOURCES) -Wl,--gc-sections -o $@

flash: riasmc_serial_fw.hex
	avrdude -p atmega328p -c arduino -P $(PORT) -b 115200 -D -U flash:w:$<:i

clean:
	rm -f riasmc_serial_fw.elf riasmc_serial_fw.hex

.PHONY: flash clean
