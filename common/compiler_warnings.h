// Warnings the compiler gives wrongly, silenced only around the code where they arise, each with its
// reason. Nothing here changes what the code does.
#pragma once

// GCC 12's -Wrestrict reports an impossible overlap ("accessing 9223372036854775810 or more bytes at
// offsets [2, 9223372036854775807] ... may overlap") when a one-character string literal is joined
// to a std::string (`"[" + std::string(host)`), from the memcpy that std::string's operator+ inlines
// at -O2: a false positive in GCC's analysis, GCC bug 105329, fixed in GCC 13. Debian 12's compiler is
// GCC 12.2, so a newcomer's first build would show it. BEGIN/END wrap the functions where it arises;
// on other compilers and versions they are empty, and every other warning stays on.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#define CHAINLAB_GCC12_FALSE_WRESTRICT_BEGIN _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wrestrict\"")
#define CHAINLAB_GCC12_FALSE_WRESTRICT_END _Pragma("GCC diagnostic pop")
#else
#define CHAINLAB_GCC12_FALSE_WRESTRICT_BEGIN
#define CHAINLAB_GCC12_FALSE_WRESTRICT_END
#endif
