#include "core/voxel_field.h"

#include "core/vdb_field.h"
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <tbb/parallel_for.h>

namespace ibatm {

VoxelField voxelValues(const Volume& volume)
{
    VoxelField f;
    f.dims = volume.geometry().dims;
    const size_t n = size_t(f.dims[0] * f.dims[1] * f.dims[2]);
    if (volume.dense) {
        f.values.resize(n);
        const VolumeStats& st = volume.dense->stats();
        normaliseValues(volume.dense->raw(), st.windowLo, st.windowHi, f.values.data());
        return f;
    }
    f.values.resize(n);
    tbb::parallel_for(int64_t(0), f.dims[2], [&](int64_t k) {
        const VdbField::Sampler sampler = volume.vdb->sampler();  // accessors are per thread
        for (int64_t j = 0; j < f.dims[1]; ++j)
            for (int64_t i = 0; i < f.dims[0]; ++i) f.values[f.index(i, j, k)] = float(sampler.voxelDouble(i, j, k));
    });
    return f;
}

}  // namespace ibatm
