/// @file vdb_field.h
/// @brief A scalar OpenVDB grid sampled sparsely through its tree (SPEC §1–2): what
///        the renderer sees of it, without OpenVDB's headers or library.
///
/// OpenVDB costs about 90 ms of CPU to load and initialise, most of what `ibatm` would
/// spend starting up, so the ibatm executable does not link it: the OpenVDB side of a
/// VdbField (core/openvdb_field.h) lives in libibatm_vdb.so, loaded by the first
/// readVdb() (core/vdb_reader.h). This interface is all that the rest of core calls;
/// its implementation's functions are reached through virtual calls only.
///
/// The grid is never densified. The box of voxel centres is the active-voxel
/// bounding box; inside it, inactive voxels read as the background. Values are
/// normalised per voxel as they are fetched (NaN → 0, ±Inf → 1/0, clamp to the
/// window) and then interpolated trilinearly, exactly as the dense path does. The
/// normalised gradient ∇s/G lives in a Vec3f grid over the active voxels dilated by
/// one, computed once when something needs it. Each thread makes its own Sampler,
/// because OpenVDB value accessors cache tree nodes and are not thread-safe.
#pragma once

#include "core/volume.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace ibatm {

class MacroGrid;

class VdbField {
public:
    /// One thread's accessors into the grids (core/openvdb_field.h implements it).
    class SamplerImpl {
    public:
        virtual ~SamplerImpl() = default;
        virtual std::unique_ptr<SamplerImpl> clone() const = 0;  ///< fresh accessors
        virtual float value(float x, float y, float z) const = 0;
        virtual void gradient(float x, float y, float z, float out[3]) const = 0;
        virtual double valueDouble(double x, double y, double z) const = 0;
        virtual void gradientDouble(double x, double y, double z, double out[3]) const = 0;
        virtual double voxelDouble(int64_t i, int64_t j, int64_t k) const = 0;
    };

    /// Per-thread sampling state. Coordinates are box-local index coordinates in
    /// [0, dims-1] (local = index - indexMin), as for DenseSampler.
    /// A copy gets accessors of its own, so copying a Sampler into each task is safe.
    class Sampler {
    public:
        explicit Sampler(const VdbField& field) : mImpl(field.newSampler()) {}
        Sampler(const Sampler& other) : mImpl(other.mImpl->clone()) {}
        Sampler& operator=(const Sampler& other)
        {
            if (this != &other) mImpl = other.mImpl->clone();
            return *this;
        }
        Sampler(Sampler&&) noexcept = default;
        Sampler& operator=(Sampler&&) noexcept = default;
        ~Sampler() = default;
        /// Trilinear s.
        float value(float x, float y, float z) const { return mImpl->value(x, y, z); }
        /// Trilinear ∇s/G (needs computeGradients()).
        void gradient(float x, float y, float z, float out[3]) const { mImpl->gradient(x, y, z, out); }
        /// The same in double, from the grid's own values; gradient computed on the fly
        /// from the SPEC §2 stencil (for the reference path and tests).
        double valueDouble(double x, double y, double z) const { return mImpl->valueDouble(x, y, z); }
        void gradientDouble(double x, double y, double z, double out[3]) const
        {
            mImpl->gradientDouble(x, y, z, out);
        }
        /// The normalised value of one voxel (box-local index), in double.
        double voxelDouble(int64_t i, int64_t j, int64_t k) const { return mImpl->voxelDouble(i, j, k); }

    private:
        std::unique_ptr<SamplerImpl> mImpl;
    };

    virtual ~VdbField() = default;

    virtual const VolumeGeometry& geometry() const = 0;
    virtual const VolumeStats& stats() const = 0;
    virtual const std::string& gridName() const = 0;

    /// Replaces the grid transform's spacing and origin (config `spacing`/`origin`).
    virtual void setWorld(const std::array<double, 3>& spacing, const std::array<double, 3>& origin) = 0;
    /// Sets VolumeStats::source and ::checksum (the loader knows the file, not the grid).
    virtual void setSource(const std::string& source, const std::string& checksum) = 0;

    virtual void computeGradients() = 0;
    virtual bool hasGradients() const = 0;
    virtual double gradientMax() const = 0;

    /// The skipping grid of this field (with gradient bounds once computeGradients() ran).
    virtual std::shared_ptr<const MacroGrid> macroGrid() const = 0;

    Sampler sampler() const { return Sampler(*this); }
    /// A new thread's accessors (what Sampler is made of).
    virtual std::unique_ptr<SamplerImpl> newSampler() const = 0;
};

}  // namespace ibatm
