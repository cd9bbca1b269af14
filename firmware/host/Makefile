# Host build of the portable core and its script driver (the tests compile the same way).
#   make            -> wbk_driver
#   make bench      -> cost of the core per received byte and per tick on this machine
#   make stubcheck  -> firmware/pico/main.c compiled against the pico-sdk stub (types only, not a build)
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -O2
CORE = ../core

wbk_driver: wbk_driver.c $(CORE)/wbk_core.c $(CORE)/wbk_proto.c $(CORE)/wbk_core.h $(CORE)/wbk_proto.h
	$(CC) $(CFLAGS) -I$(CORE) wbk_driver.c $(CORE)/wbk_core.c $(CORE)/wbk_proto.c -o $@

bench: wbk_driver
	./wbk_driver --bench 200000

stubcheck:
	$(CC) -std=c11 -Wall -Wextra -Werror -O2 -Ipico_stub -I$(CORE) -c ../pico/main.c -o /dev/null

clean:
	rm -f wbk_driver

.PHONY: bench stubcheck clean
