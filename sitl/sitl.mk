# sitl/: the software-in-the-loop harness. Plant library (C++17, Eigen) at
# $(BUILD)/sitl/libfcplant.a and its Check suites (tests/sitl/).
EIGEN_CFLAGS := -I/usr/include/eigen3
SITL_CXXFLAGS := -std=c++17 -O2 -Wall -Wextra -Wpedantic -Werror -ffp-contract=off $(EIGEN_CFLAGS) -Isitl/plant/include

PLANT_SRCS := $(wildcard sitl/plant/src/*.cpp)
PLANT_OBJS := $(patsubst sitl/plant/src/%.cpp,$(BUILD)/sitl/plant/%.o,$(PLANT_SRCS))
PLANT_HDRS := $(wildcard sitl/plant/include/fcswarm/*.hpp)
PLANT_LIB := $(BUILD)/sitl/libfcplant.a

.PHONY: sitl-plant
sitl-plant: $(PLANT_LIB)
all: sitl-plant

$(BUILD)/sitl/plant/%.o: sitl/plant/src/%.cpp $(PLANT_HDRS)
	@mkdir -p $(dir $@)
	$(CXX) $(SITL_CXXFLAGS) -c $< -o $@

$(PLANT_LIB): $(PLANT_OBJS)
	@rm -f $@
	ar rcs $@ $^

# --- tests/sitl/: Check suites of the plant (one binary, one file per topic) ---
SITLT_CXXFLAGS := $(SITL_CXXFLAGS) -Itests/sitl $(shell pkg-config --cflags check 2>/dev/null)
SITLT_LIBS := $(shell pkg-config --libs check 2>/dev/null)
SITLT_SRCS := $(wildcard tests/sitl/*.cpp)
SITLT_BIN := $(BUILD)/tests/sitl/plant_tests

$(SITLT_BIN): $(SITLT_SRCS) $(wildcard tests/sitl/*.hpp) $(PLANT_HDRS) $(PLANT_LIB)
	@mkdir -p $(dir $@)
	$(CXX) $(SITLT_CXXFLAGS) $(SITLT_SRCS) $(PLANT_LIB) $(SITLT_LIBS) -lm -o $@

.PHONY: sitl-plant-tests
sitl-plant-tests: $(SITLT_BIN)
	@CK_FORK=yes $(SITLT_BIN)
TEST_TARGETS += sitl-plant-tests
