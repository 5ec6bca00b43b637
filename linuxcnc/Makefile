# The HAL components, built with LinuxCNC's own rules (Makefile.modinc, from linuxcnc-uspace-dev):
#   make -C linuxcnc            snapff.so, snapff_plant.so
#   make -C linuxcnc install    into LinuxCNC's module directory, where loadrt finds it (root)
# The top-level `make linuxcnc` does both.
MODINC := $(shell halcompile --print-modinc)
obj-m += snapff.o snapff_plant.o
snapff-objs := snapff_module.o
snapff_plant-objs := snapff_plant_module.o
include $(MODINC)
EXTRA_CFLAGS += -I$(CURDIR)/../core/include -I$(CURDIR) -std=gnu99 -ffp-contract=off
