// cpp-httplib (Debian's libcpp-httplib-dev) for the dashboard, without the `_res` macro of
// <resolv.h> (which httplib.h includes): Eigen, included by the campaign's and store's headers, names parameters
// `_res`, and the macro turns them into calls.
#pragma once

#include <httplib.h>
#undef _res
