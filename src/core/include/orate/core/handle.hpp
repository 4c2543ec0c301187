// Owning handles for C library objects.
//
//   using SndfileHandle = orate::CHandle<SNDFILE, sf_close>;
//   SndfileHandle file(sf_open(...));   // sf_close runs when it goes out of scope
#pragma once

#include <memory>

namespace orate {

template <auto Free>
struct CFree {
  template <typename T>
  void operator()(T* object) const {
    Free(object);
  }
};

template <typename T, auto Free>
using CHandle = std::unique_ptr<T, CFree<Free>>;

}  // namespace orate
