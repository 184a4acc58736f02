// Boost.Asio for the daemon. Boost 1.74's awaitable.hpp uses std::exchange without including
// <utility>, which C++20 standard libraries no longer pull in for it.
#pragma once

#include <utility>

#include <boost/asio.hpp>
