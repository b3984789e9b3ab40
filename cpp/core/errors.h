#pragma once
/// The engine's exception hierarchy. The binding translates them to Python:
/// InvalidInput -> shapeblend.InvalidInputError (a ValueError), Unsupported ->
/// shapeblend.UnsupportedError (a RuntimeError), Cancelled -> shapeblend.CancelledError.
/// Messages say what was received and what to do about it.
#include <stdexcept>
#include <string>

namespace shapeblend {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};
/// Bad values: wrong sizes, NaN, out-of-range indices, empty meshes.
struct InvalidInput : Error {
    using Error::Error;
};
/// Valid input that a method cannot handle.
struct Unsupported : Error {
    using Error::Error;
};
/// The progress callback asked to stop.
struct Cancelled : Error {
    using Error::Error;
};

}  // namespace shapeblend
