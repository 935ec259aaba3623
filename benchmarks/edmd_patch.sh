#!/bin/sh
# Patch and build Smallenburg's EDMD (github.com/FSmallenburg/EDMD) for benchmarks/peer_compare.py.
# No EDMD code is part of granflow: this script edits a copy you extracted yourself, outside
# this repository (benchmarks/README.md, "Peers").
#
#   sh benchmarks/edmd_patch.sh DIR                      # DIR/Single/md and DIR/Multi/md
#   sh benchmarks/edmd_patch.sh DIR grow N X RATIO PHI   # DIR/Grow/grow_N_X_RATIO_PHI: N spheres, a fraction
#                                                        # X of diameter 1, the rest RATIO, at PHI
#
# DIR holds EDMD's Single/, Multi/ and Grow/ folders, e.g. from a clone:
#   git --git-dir=EDMD/.git archive HEAD | tar -x -C DIR
#
# The edit for timing, the same in Single and Multi: the thermostat off (usethermostat = 0;
# Multi ships with it off) and main() replaced by one that reads `CONFIG WARM MEAS [snapshot]`,
# runs WARM collisions per particle (WARM N / 2 collisions, granflow's count), then times MEAS
# more and prints `coll_per_s=` (wall clock) and `cpu_coll_per_s=` (its CPU time, which a
# loaded machine distorts less); with a fourth argument it also writes the
# final state to snapshot_end.sph (EDMD's own writer), which melts a Grow packing. The event loop,
# the event calendar, the neighbour lists (shell 1.5) and the write events every time unit are
# EDMD's own, untouched. Built as EDMD's Makefiles do: gcc -Ofast -funroll-loops -march=native.
set -eu
DIR=$1
CFLAGS="-Wall -Ofast -funroll-loops -march=native"

patch_main() {  # $1 = the .c file
    src=$1
    if grep -q "coll_per_s=" "$src"; then return; fi
    sed -i 's/^const int usethermostat = 1;/const int usethermostat = 0;/' "$src"
    sed -i 's/^#include <stdio.h>/#include <stdio.h>\n#include <time.h>/' "$src"
    awk 'BEGIN { skip = 0 }
         /^int main\(\)/ && !done { skip = 1; done = 1
             print "int main(int argc, char** argv)"
             print "{"
             print "    if (argc < 4) { printf(\"usage: md CONFIG.sph WARM MEAS [snapshot]\\n\"); return 1; }"
             print "    strncpy(inputfilename, argv[1], sizeof(inputfilename) - 1);"
             print "    init();"
             print "    unsigned int nwarm = (unsigned int)(atof(argv[2]) * N / 2);"
             print "    unsigned int nmeas = (unsigned int)(atof(argv[3]) * N / 2);"
             print "    while (colcounter < nwarm) step();"
             print "    unsigned int c0 = colcounter;"
             print "    struct timespec t0, t1, u0, u1;"
             print "    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &u0);"
             print "    clock_gettime(CLOCK_MONOTONIC, &t0);"
             print "    while (colcounter - c0 < nmeas) step();"
             print "    clock_gettime(CLOCK_MONOTONIC, &t1);"
             print "    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &u1);"
             print "    double dt = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);"
             print "    double du = (u1.tv_sec - u0.tv_sec) + 1e-9 * (u1.tv_nsec - u0.tv_nsec);"
             print "    printf(\"collisions=%u seconds=%.6f cpu_seconds=%.6f cpu_coll_per_s=%.6g\\n\", colcounter - c0, dt, du, (colcounter - c0) / du);"
             print "    printf(\"coll_per_s=%.6g\\n\", (colcounter - c0) / dt);"
             print "    if (argc > 4) outputsnapshot();"
             print "    return 0;"
             print "}"
             next }
         skip && /^}/ { skip = 0; next }
         !skip { print }' "$src" > "$src.new"
    mv "$src.new" "$src"
}

if [ "${2:-}" = grow ]; then
    N=$3; X=$4; RATIO=$5; PHI=$6; TAG="${N}_${X}_${RATIO}_${PHI}"
    G="$DIR/Grow"
    sed -e "s/^#define N .*/#define N $N/" \
        -e "s/^double targetpackfrac = [0-9.]*;/double targetpackfrac = $PHI;/" \
        -e "s/^double composition = [0-9.]*;/double composition = $X;/" \
        -e "s/^double sizeratio = [0-9.]*;/double sizeratio = $RATIO;/" \
        "$G/mdgrow.c" > "$G/mdgrow_$TAG.c"
    gcc $CFLAGS -o "$G/grow_$TAG" "$G/mdgrow_$TAG.c" -lm
    echo "built $G/grow_$TAG (run it in an empty folder: it writes last.sph)"
    exit 0
fi

patch_main "$DIR/Single/mdSingle.c"
patch_main "$DIR/Multi/mdMulti.c"
(cd "$DIR/Single" && gcc $CFLAGS mdSingle.c -o md -lm)
(cd "$DIR/Multi" && gcc $CFLAGS mdMulti.c -o md -lm)
echo "built $DIR/Single/md and $DIR/Multi/md: md CONFIG.sph WARM MEAS [snapshot]"
