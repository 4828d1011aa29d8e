WT = ../../..
CFLAGS = -std=c11 -O2 -g -Wall -Wextra -D_POSIX_C_SOURCE=200809L -fopenmp -I$(WT)/include -I$(WT)/src/core
LDLIBS = $(WT)/build/libslabtrack.a $(shell pkg-config --libs fftw3 lapacke inih) -lgsl -lopenblas -lm -fopenmp
all: km
%: %.c
	$(CC) $(CFLAGS) $< $(LDLIBS) -o $@
