#include <pybind11/pybind11.h>

#include "bindings.h"
#include "core/errors.h"

namespace py = pybind11;

namespace shapeblend::python {
namespace {

/// A new exception class `shapeblend.<name>` deriving from `bases` (a class or a tuple).
PyObject* new_exception(const char* name, PyObject* bases, const char* doc) {
    const std::string qualified = std::string("shapeblend.") + name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
    if (!type) throw py::error_already_set();
    return type;
}

}  // namespace

void bind_errors(py::module_& m) {
    // Kept alive for the life of the process (the module holds references too).
    static PyObject* error = new_exception("Error", PyExc_Exception, "Base class of shapeblend's errors.");
    static PyObject* invalid = new_exception(
        "InvalidInputError", py::make_tuple(py::handle(error), py::handle(PyExc_ValueError)).release().ptr(),
        "Bad input values: the message says what was received and what to do.");
    static PyObject* unsupported = new_exception(
        "UnsupportedError", py::make_tuple(py::handle(error), py::handle(PyExc_RuntimeError)).release().ptr(),
        "Valid input that the chosen method cannot handle.");
    static PyObject* cancelled = new_exception("CancelledError", error, "The work was cancelled through the progress callback.");
    m.attr("Error") = py::handle(error);
    m.attr("InvalidInputError") = py::handle(invalid);
    m.attr("UnsupportedError") = py::handle(unsupported);
    m.attr("CancelledError") = py::handle(cancelled);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InvalidInput& e) {
            PyErr_SetString(invalid, e.what());
        } catch (const Unsupported& e) {
            PyErr_SetString(unsupported, e.what());
        } catch (const Cancelled& e) {
            PyErr_SetString(cancelled, e.what());
        } catch (const Error& e) {
            PyErr_SetString(error, e.what());
        }
    });
}

}  // namespace shapeblend::python
