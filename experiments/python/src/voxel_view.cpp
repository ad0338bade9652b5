#include "voxel_view.h"

#include <cstdint>

#include <unistd.h>

namespace py = pybind11;

namespace ibatm::python {

namespace {

bool covers(const void* base, size_t size, uintptr_t begin, uintptr_t end)
{
    const auto b = reinterpret_cast<uintptr_t>(base);
    return b <= begin && end <= b + size;
}

/// Whether an object on the array's base chain holds every byte of [begin, end): a
/// contiguous array (all its bytes are voxels, so readable), or a buffer object (the
/// buffer protocol promises its `len` bytes). numpy links a view to the array or
/// buffer that owns the memory, so the chain is short.
bool bufferCovers(const py::array& array, uintptr_t begin, uintptr_t end)
{
    py::object o = py::reinterpret_borrow<py::object>(array);
    for (int depth = 0; depth < 64 && !o.is_none(); ++depth) {
        if (!py::isinstance<py::array>(o)) {
            Py_buffer view;
            if (PyObject_GetBuffer(o.ptr(), &view, PyBUF_SIMPLE) != 0) {
                PyErr_Clear();  // not a buffer, or not a contiguous one: no promise
                return false;
            }
            const bool ok = covers(view.buf, size_t(view.len), begin, end);
            PyBuffer_Release(&view);
            return ok;
        }
        const auto a = py::reinterpret_borrow<py::array>(o);
        const bool isContiguous = (a.flags() & py::array::c_style) || (a.flags() & py::array::f_style);
        if (isContiguous && covers(a.data(), size_t(a.nbytes()), begin, end)) return true;
        o = a.base();
    }
    return false;
}

}  // namespace

std::string whyNotViewable(const py::array& array)
{
    if (!(array.flags() & py::array::c_style))
        return "its voxels are not contiguous with x fastest ([z, y, x] C order, or [x, y, z] Fortran order "
               "with axes=\"xyz\")";
    if (!array.dtype().attr("isnative").cast<bool>()) return "its byte order is not the host's";
    const auto data = reinterpret_cast<uintptr_t>(array.data());
    if (data % uintptr_t(array.itemsize()) != 0) return "its data is not aligned to the voxel size";
    // The kSlack bytes after the last one must be readable: in the last byte's page
    // (memory is mapped by whole pages), or inside a buffer that holds the array.
    const uintptr_t end = data + uintptr_t(array.nbytes());
    const auto page = uintptr_t(::sysconf(_SC_PAGESIZE));
    if ((end - 1) / page == (end - 1 + VoxelBytes::kSlack) / page) return "";
    if (bufferCovers(array, data, end + VoxelBytes::kSlack)) return "";
    return "it ends within " + std::to_string(VoxelBytes::kSlack) +
           " bytes of a page's end, where the samplers' reads past the last voxel could fault";
}

VoxelBytes viewVoxels(const py::array& array)
{
    PyObject* owner = array.inc_ref().ptr();
    std::shared_ptr<const void> keepAlive(owner, [](const void* p) {
        if (!Py_IsInitialized()) return;  // the interpreter is gone, and the memory with it
        py::gil_scoped_acquire gil;
        Py_DECREF(static_cast<PyObject*>(const_cast<void*>(p)));
    });
    return VoxelBytes::view(std::move(keepAlive), static_cast<const std::byte*>(array.data()), size_t(array.nbytes()));
}

}  // namespace ibatm::python
