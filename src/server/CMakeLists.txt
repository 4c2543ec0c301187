# Boost.Beast and Boost.Asio are header-only (Debian's libboost-dev); server.cpp is the one file
# that includes them.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
orate_library(server
  SOURCES phrases.cpp protocol.cpp live_session.cpp server.cpp
  PUBLIC_DEPS orate::pipeline
  PRIVATE_DEPS Boost::headers Threads::Threads)
