// The consumer project's own engine/core/math.h, on its include path beside the installed
// sabodem: sabodem's headers include theirs as "sabodem/engine/core/math.h", so this one must never
// be reached from them (tests/install/install_test.sh).
#pragma once
#error "the consumer's own engine/core/math.h was included in place of sabodem's"
