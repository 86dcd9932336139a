# Thin wrapper over CMake/CTest. `make demo` and `make check` install any
# missing Debian packages first (scripts/install-deps).
BUILD      ?= build
BUILD_ASAN ?= build-asan
JOBS       ?= $(shell nproc)
PREFIX     ?= /usr/local
CMAKE_ARGS ?=
export OMPI_ALLOW_RUN_AS_ROOT ?= 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM ?= 1

.PHONY: all deps build demo check check-asan bench install format lint clean paper

all: build

deps:
	@bash scripts/install-deps

$(BUILD)/Makefile: CMakeLists.txt
	cmake -S . -B $(BUILD) -DCMAKE_C_COMPILER=mpicc -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_ARGS)

build: deps $(BUILD)/Makefile
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	@bash scripts/demo $(BUILD)/demorph

check: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

check-asan: deps
	cmake -S . -B $(BUILD_ASAN) -DCMAKE_C_COMPILER=mpicc -DDEMORPH_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug
	cmake --build $(BUILD_ASAN) -j $(JOBS)
	cd $(BUILD_ASAN) && ctest --output-on-failure -j $(JOBS) -LE long

# the paper's figures and report (docs/paper.md); PAPER_QUALITY=quick for coarse meshes
PAPER_QUALITY ?= full
paper: build
	nice $(BUILD)/demorph paper -paper_quality $(PAPER_QUALITY) -output_dir results/paper

bench: build
	@bash bench/run $(BUILD)

install: build
	cmake --install $(BUILD)

format:
	clang-format -i $$(git ls-files '*.c' '*.h')

lint:
	cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability \
	  --inline-suppr --suppress=missingIncludeSystem -Iinclude src app

clean:
	rm -rf $(BUILD) $(BUILD_ASAN)
