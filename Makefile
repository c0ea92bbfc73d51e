# ecodrive — see README.md.  Two commands: `make run` and `make test`.
# `make` (the first goal, all) builds the program and the ./ecodrive link.
.DEFAULT_GOAL := all
CC      ?= cc
CSTD    := -std=c11 -D_DEFAULT_SOURCE
WARN    := -Wall -Wextra -Werror
OPT     ?= -O2 -g
SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

# ---- rooms: one static library each, linked from the top down (cli -> ui -> scores -> model) ----
# The model (src/, src/effects/; never src/cli/) links with no curses, SQLite or cairo; the store
# (scores/) needs SQLite; the cab (ui/) needs curses; the commands (src/cli/) sit on all three.
# cairo (ui/plot.c), ICU (scores/spoof.c) and libxml2 (src/railml.c) are not linked: each is
# loaded when first needed (src/dynlib.c), so a command that draws nothing does not map them;
# their headers are still what the files are compiled against.  A test links only the rooms it tests, so a room reaching above
# itself fails to link.
ROOMS      := cli ui scores model
# the model's files include the importers' rooms: ttobench (the TTOBench reader), tto_import and
# tto_export, railml, line_import (the one pipeline they feed), line_write, outdir (beside outfile)
SRC_model  := $(wildcard src/*.c src/effects/*.c)
SRC_scores := $(wildcard scores/*.c)
SRC_ui     := $(wildcard ui/*.c)
SRC_cli    := $(filter-out src/cli/main.c,$(wildcard src/cli/*.c))
SRC_bench  := $(wildcard bench/*.c)
LDLIBS_model  := -linih -lcjson -lgsl -lgslcblas -ldl -lm
# libpq is not linked: scores/db.c loads it (dlopen) when a server is named, so a command on a file
# does not pay its start-up; the benchmarks call it themselves and link it
PQ_LIBS := $(shell pkg-config --libs libpq 2>/dev/null || echo -lpq)
LDLIBS_scores := -lsqlite3 -lxxhash -lunistring -pthread
LDLIBS_ui     := -lncursesw
LDLIBS_cli    := -pthread
TESTLIBS := -lcmocka

# the rooms each test links (default: the model alone)
ROOMS_test_scores       := scores model
ROOMS_test_ui           := ui scores model
ROOMS_test_fuzz_regress := ui scores model
ROOMS_test_plan_cache   := scores model
ROOMS_test_report       := scores model
rooms_of   = $(or $(ROOMS_$(1)),model)
room_libs  = $(foreach r,$(1),$(2)/lib$(r).a)
room_ldlibs = $(foreach r,$(1),$(LDLIBS_$(r)))

TESTS   := $(patsubst tests/%.c,%,$(wildcard tests/test_*.c))
TEST_HELPERS := $(filter-out $(wildcard tests/test_*.c),$(wildcard tests/*.c))

REL := build/rel
SAN := build/san
FZ  := build/fuzz

# railML in (src/railml.c) reads with libxml2, whose headers are under /usr/include/libxml2
XML_CFLAGS := $(shell pkg-config --cflags libxml-2.0 2>/dev/null || echo -I/usr/include/libxml2)
$(REL)/src/railml.o $(SAN)/src/railml.o $(FZ)/src/railml.o: CSTD += $(XML_CFLAGS)
# the PostgreSQL back-end of the store (scores/db.c) talks to the server through libpq
PQ_CFLAGS := $(shell pkg-config --cflags libpq 2>/dev/null || echo -I/usr/include/postgresql)
$(REL)/scores/db.o $(SAN)/scores/db.o $(FZ)/scores/db.o $(REL)/bench/bench_scores.o: CSTD += $(PQ_CFLAGS)

# the plan cache's key names the build (scores/plan_cache.h): a hash of the model's sources and
# the plan's code, so a cached reference plan is never read by an ecodrive whose engine differs
PLAN_SRC := $(sort $(wildcard src/*.c src/*.h src/effects/*.c src/effects/*.h) scores/score_plan.c scores/plan_cache.c scores/plan_cache.h)
MODEL_ID := $(shell cat $(PLAN_SRC) | sha1sum | cut -c1-16)
$(REL)/scores/plan_cache.o $(SAN)/scores/plan_cache.o $(FZ)/scores/plan_cache.o: CSTD += -DED_MODEL_ID='"$(MODEL_ID)"'
# where `make install` puts the data (lines, stock, scores/policy.ini): the installed program
# (build/install/ecodrive) has $(PREFIX)/share/ecodrive compiled in as its last place to look
# (src/setup.c), and is rebuilt when PREFIX changes — build/prefix keeps the PREFIX it was built
# for, rewritten only when it differs.  The build tree's program finds its data in the source
# tree (src/setup.c), whatever PREFIX.
PREFIX ?= /usr/local
INST := build/install
PREFIX_STAMP := build/prefix
# ecodrive --version: the release and the commit (git describe), how it was built; build/version
# keeps them, rewritten only when they change, and main.o depends on it
VERSION := 0.26
GIT_DESC := $(shell git describe --always --dirty 2>/dev/null || echo "no git")
VERSION_TEXT := $(VERSION) ($(GIT_DESC))
VERSION_STAMP := build/version
$(shell mkdir -p build; [ "$$(cat $(PREFIX_STAMP) 2>/dev/null)" = "$(PREFIX)" ] || echo "$(PREFIX)" > $(PREFIX_STAMP))
$(shell [ "$$(cat $(VERSION_STAMP) 2>/dev/null)" = "$(VERSION_TEXT)" ] || echo "$(VERSION_TEXT)" > $(VERSION_STAMP))
$(REL)/src/cli/main.o $(SAN)/src/cli/main.o: $(VERSION_STAMP)
$(REL)/src/cli/main.o: CSTD += -DED_VERSION='"$(VERSION_TEXT)"' -DED_BUILD='"release, $(CC) $(OPT)"'
$(SAN)/src/cli/main.o: CSTD += -DED_VERSION='"$(VERSION_TEXT)"' -DED_BUILD='"ASan + UBSan, $(CC) -O1 -g"' 
$(REL)/scores/plan_cache.o $(SAN)/scores/plan_cache.o $(FZ)/scores/plan_cache.o: $(PLAN_SRC)

.PHONY: all run test bench deps clean check-rel check-san check-valgrind fuzz fuzz-build install uninstall man completion test-build test-lanes lane-rel lane-san lane-san-sh lane-valgrind
# keep every object: the suite builds three trees and make must not delete them as intermediates
.SECONDARY:
.SECONDEXPANSION:
all: deps ecodrive

deps:
	@sh .ci/deps.sh

# ---- objects, one tree per flavour ----
$(REL)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(WARN) $(OPT) -MMD -MP -c $< -o $@
$(SAN)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(WARN) -O1 -g $(SANFLAGS) -MMD -MP -c $< -o $@

# $(call ROOM_LIB,TREE,ROOM): TREE/libROOM.a from the room's objects in that tree
define ROOM_LIB
$(1)/lib$(2).a: $$(patsubst %.c,$(1)/%.o,$$(SRC_$(2)))
	@rm -f $$@
	$$(AR) rcs $$@ $$^
endef
$(foreach t,$(REL) $(SAN) $(FZ),$(foreach r,$(ROOMS),$(eval $(call ROOM_LIB,$(t),$(r)))))

REL_TH  := $(patsubst %.c,$(REL)/%.o,$(TEST_HELPERS))
SAN_TH  := $(patsubst %.c,$(SAN)/%.o,$(TEST_HELPERS))

$(REL)/ecodrive: $(REL)/src/cli/main.o $(call room_libs,$(ROOMS),$(REL))
	$(CC) $(OPT) $^ -o $@ $(call room_ldlibs,$(ROOMS))
$(SAN)/ecodrive: $(SAN)/src/cli/main.o $(call room_libs,$(ROOMS),$(SAN))
	$(CC) $(SANFLAGS) $^ -o $@ $(call room_ldlibs,$(ROOMS))
$(REL)/tests/test_fuzz_regress: $(REL)/tests/fuzz/harness.o
$(SAN)/tests/test_fuzz_regress: $(SAN)/tests/fuzz/harness.o
$(REL)/tests/%: $(REL)/tests/%.o $(REL_TH) $$(call room_libs,$$(call rooms_of,$$*),$(REL))
	$(CC) $(OPT) $(filter %.o,$^) $(call room_libs,$(call rooms_of,$*),$(REL)) -o $@ $(call room_ldlibs,$(call rooms_of,$*)) $(TESTLIBS)
$(SAN)/tests/%: $(SAN)/tests/%.o $(SAN_TH) $$(call room_libs,$$(call rooms_of,$$*),$(SAN))
	$(CC) $(SANFLAGS) $(filter %.o,$^) $(call room_libs,$(call rooms_of,$*),$(SAN)) -o $@ $(call room_ldlibs,$(call rooms_of,$*)) $(TESTLIBS)
# the benchmarks (bench/) live only here, never in ecodrive
BENCH_ROOMS := ui scores model
$(REL)/ecodrive-bench: $(patsubst %.c,$(REL)/%.o,$(SRC_bench)) $(call room_libs,$(BENCH_ROOMS),$(REL))
	$(CC) $(OPT) $^ -o $@ $(call room_ldlibs,$(BENCH_ROOMS)) $(PQ_LIBS)

# a link in the top directory, so the README's commands can say ./ecodrive
ecodrive: $(REL)/ecodrive
	@ln -sf $(REL)/ecodrive ecodrive

# the installed program: the release objects, with its own setup.o (the PREFIX's data directory);
# the linker takes setup's symbols from it and never from libmodel.a's member
$(INST)/setup.o: src/setup.c $(PREFIX_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -DED_DATADIR='"$(PREFIX)/share/ecodrive"' $(WARN) $(OPT) -MMD -MP -c $< -o $@
$(INST)/ecodrive: $(REL)/src/cli/main.o $(INST)/setup.o $(call room_libs,$(ROOMS),$(REL))
	$(CC) $(OPT) $^ -o $@ $(call room_ldlibs,$(ROOMS))

# the man pages ecodrive(1), ecodrive-COMMAND(1) and the bash completion, generated from the
# program's own --help and option tables (tools/mkman.sh, tools/mkcompletion.sh)
MAN_DIR := $(REL)/man
$(MAN_DIR)/ecodrive.1: $(REL)/ecodrive tools/mkman.sh
	@rm -rf $(MAN_DIR)
	@sh tools/mkman.sh $(REL)/ecodrive $(MAN_DIR)
$(REL)/ecodrive.bash: $(REL)/ecodrive tools/mkcompletion.sh
	sh tools/mkcompletion.sh $(REL)/ecodrive > $@.tmp && mv $@.tmp $@
man: $(MAN_DIR)/ecodrive.1
completion: $(REL)/ecodrive.bash

# the program in $(PREFIX)/bin, the data in $(PREFIX)/share/ecodrive (DESTDIR for packaging:
# the files go under $(DESTDIR), the program still looks in $(PREFIX))
install: $(INST)/ecodrive $(MAN_DIR)/ecodrive.1 $(REL)/ecodrive.bash
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/ecodrive/scores
	install -m 755 $(INST)/ecodrive $(DESTDIR)$(PREFIX)/bin/ecodrive
	cp -R lines stock $(DESTDIR)$(PREFIX)/share/ecodrive/
	install -m 644 scores/policy.ini $(DESTDIR)$(PREFIX)/share/ecodrive/scores/policy.ini
	install -d $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/bash-completion/completions
	install -m 644 $(MAN_DIR)/*.1 $(DESTDIR)$(PREFIX)/share/man/man1/
	install -m 644 $(REL)/ecodrive.bash $(DESTDIR)$(PREFIX)/share/bash-completion/completions/ecodrive

# what install put there, and nothing else (the data directory whole: it is the program's own)
uninstall:
	rm -f $(DESTDIR)$(PREFIX)/bin/ecodrive
	rm -rf $(DESTDIR)$(PREFIX)/share/ecodrive
	rm -f $(DESTDIR)$(PREFIX)/share/man/man1/ecodrive.1 $(DESTDIR)$(PREFIX)/share/man/man1/ecodrive-*.1
	rm -f $(DESTDIR)$(PREFIX)/share/bash-completion/completions/ecodrive

run: deps ecodrive
	./ecodrive drive 2>/dev/null || ./ecodrive run --line lines/demo --stock stock/592 --driver-model coast

# each test: "== NAME (lane)" before, "   NAME (lane): N s" after; REL_SH picks the shell tests
# (check-rel: every one; the release lane of make test: the *_rel.sh ones but the cab's)
TIMED = s=$$(date +%s); $(1) || exit 1; echo "   $(2): $$(( $$(date +%s) - s )) s"
REL_SH ?= tests/*.sh
check-rel: $(REL)/ecodrive $(addprefix $(REL)/tests/,$(TESTS))
	@[ -n "$(NO_TESTS)" ] || for t in $(TESTS); do echo "== $$t (release)"; $(call TIMED,$(REL)/tests/$$t,$$t (release)); done
	@for t in $(REL_SH); do echo "== $$t (release)"; $(call TIMED,ECODRIVE=$(REL)/ecodrive sh $$t,$$t (release)); done

# (NO_TESTS: the shell tests alone, NO_SH: the C tests alone; make test runs them in two lanes)
check-san: $(SAN)/ecodrive $(addprefix $(SAN)/tests/,$(TESTS))
	@[ -n "$(NO_TESTS)" ] || for t in $(TESTS); do echo "== $$t (ASan+UBSan)"; $(call TIMED,ASAN_OPTIONS=detect_leaks=1 $(SAN)/tests/$$t,$$t (ASan+UBSan)); done
	@[ -n "$(NO_SH)" ] || for t in tests/*.sh; do case $$t in *_rel.sh) continue;; esac; echo "== $$t (ASan+UBSan)"; $(call TIMED,ECODRIVE=$(SAN)/ecodrive sh $$t,$$t (ASan+UBSan)); done

# valgrind: the C tests (ECODRIVE_VALGRIND trims their heaviest repeats) and the loaders' bad-input
# catalogue through the program (tests/cli.sh); the other shell tests run under ASan + UBSan above.
# Memory errors and definite leaks fail it.  --read-inline-info=no: the same errors found, a report's
# frames without the inlined callees (45 ms less per process; cli.sh starts ~120).
VG_SH := tests/cli.sh
VG := valgrind -q --read-inline-info=no --child-silent-after-fork=yes --error-exitcode=125 --leak-check=full --errors-for-leak-kinds=definite,indirect --suppressions=tests/valgrind.supp
check-valgrind: $(REL)/ecodrive $(addprefix $(REL)/tests/,$(TESTS))
	@sed 's#@BIN@#$(CURDIR)/$(REL)/ecodrive#; s#@SUPP@#$(CURDIR)/tests/valgrind.supp#' tests/valgrind-wrap.sh.in > $(REL)/ecodrive-vg && chmod +x $(REL)/ecodrive-vg
	@for t in $(TESTS); do echo "== $$t (valgrind)"; $(call TIMED,ECODRIVE_VALGRIND=1 $(VG) $(REL)/tests/$$t >$(REL)/$$t.vg.log 2>&1 || { cat $(REL)/$$t.vg.log; false; },$$t (valgrind)); done
	@for t in $(VG_SH); do echo "== $$t (valgrind)"; $(call TIMED,ECODRIVE=$(REL)/ecodrive-vg sh $$t,$$t (valgrind)); done

# make test: both trees built first (-j2), then six lanes side by side (each line of output whole,
# lanes interleaved, each test's seconds after it): ASan + UBSan (its C tests and its shell tests,
# two lanes: the shell tests and valgrind, the two longest, then end together) and valgrind compute
# and share the two cores; the release tree's C tests and shell tests, the cab's tmux tests and the ghost
# follower (its own lane: five drives one after the other) mostly wait on a screen or a clock,
# and react to it in time: the two computing lanes run at nice 10, so a loaded machine slows them
# and not the follower's reactions (at 64x a look 0.5 s late is 32 s late on the line).
CAB_SH = $(filter-out tests/cab_follow_rel.sh,$(wildcard tests/cab_*_rel.sh))
test: deps
	@$(MAKE) --no-print-directory -j2 test-build
	@s=$$(date +%s); $(MAKE) --no-print-directory -j6 --output-sync=line test-lanes && \
	    echo "all tests passed ($$(( $$(date +%s) - s )) s after the build)"

test-build: $(REL)/ecodrive $(addprefix $(REL)/tests/,$(TESTS)) $(SAN)/ecodrive $(addprefix $(SAN)/tests/,$(TESTS))
test-lanes: lane-rel lane-cab lane-follow lane-san lane-san-sh lane-valgrind
lane-rel:
	@$(MAKE) --no-print-directory check-rel REL_SH="$(filter-out $(CAB_SH) tests/cab_follow_rel.sh,$(wildcard tests/*_rel.sh))"
lane-cab:
	@$(MAKE) --no-print-directory check-rel NO_TESTS=1 REL_SH="$(CAB_SH)"
lane-follow:
	@$(MAKE) --no-print-directory check-rel NO_TESTS=1 REL_SH=tests/cab_follow_rel.sh
lane-san:
	@nice -n 10 $(MAKE) --no-print-directory check-san NO_SH=1
lane-san-sh:
	@nice -n 10 $(MAKE) --no-print-directory check-san NO_TESTS=1
lane-valgrind:
	@nice -n 10 $(MAKE) --no-print-directory check-valgrind

# make bench: the figures on stdout and in bench/RESULTS.md (bench/results.sh: its first part)
bench: deps $(REL)/ecodrive $(REL)/ecodrive-bench $(REL)/tests/test_workbench
	@{ $(REL)/ecodrive-bench && REL=$(REL) sh bench/scores_pg_bench.sh && REL=$(REL) sh bench/desk_bench.sh && REL=$(REL) sh bench/workbench_bench.sh; \
	    echo $$? > build/bench.rc; } 2>&1 | ECODRIVE=$(REL)/ecodrive sh bench/results.sh bench/RESULTS.md
	@[ "$$(cat build/bench.rc)" = 0 ]

# ---- fuzzing (issue 7): libFuzzer with clang, every reader; FUZZ_SECONDS each
FUZZ_TARGETS := line stock script log policy import saved pending
FUZZ_SECONDS ?= 600
FZFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
$(FZ)/%.o: %.c
	@mkdir -p $(dir $@)
	clang $(CSTD) $(WARN) -Wno-unused-command-line-argument -Wno-missing-field-initializers -O1 -g -fsanitize=fuzzer-no-link $(FZFLAGS) -MMD -MP -c $< -o $@
FZ_ROOMS := ui scores model
$(FZ)/fuzz_%: $(FZ)/tests/fuzz/fuzz_%.o $(FZ)/tests/fuzz/harness.o $(call room_libs,$(FZ_ROOMS),$(FZ))
	clang -fsanitize=fuzzer $(FZFLAGS) $^ -o $@ $(call room_ldlibs,$(FZ_ROOMS))
fuzz-build: $(addprefix $(FZ)/fuzz_,$(FUZZ_TARGETS))

fuzz: deps
	@sh .ci/deps.sh clang libclang-rt-14-dev
	@$(MAKE) --no-print-directory $(REL)/ecodrive fuzz-build
	@sh tests/fuzz/seeds.sh
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(FZ)/crashes/$$t; \
	    echo "== fuzz $$t for $(FUZZ_SECONDS) s"; \
	    $(FZ)/fuzz_$$t $(FZ)/corpus/$$t -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
	        -artifact_prefix=$(FZ)/crashes/$$t/ -print_final_stats=1 > $(FZ)/$$t.log 2>&1; rc=$$?; \
	    grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|cov: ' $(FZ)/$$t.log | tail -3; \
	    [ $$rc -eq 0 ] || { echo "fuzz $$t: FAILED (see $(FZ)/$$t.log; crash inputs in $(FZ)/crashes/$$t: copy them to tests/fuzz/regress/$$t)"; exit 1; }; \
	done

clean:
	rm -rf build ecodrive

-include $(shell find build -name '*.d' 2>/dev/null)
