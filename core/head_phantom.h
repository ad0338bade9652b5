/// @file head_phantom.h
/// @brief `head_phantom`: an analytic, band-limited head that knows its anatomy.
///
/// Nested ellipsoids over [-1, 1]^3 (z up, the face toward −y), painted in order, each
/// over what lies under it: soft tissue (scalp), a skull shell thickened at the base of
/// the skull and the face, air cavities in that bone (two maxillary sinuses, a frontal
/// and a sphenoid sinus), cerebrospinal fluid, two denser petrous ridges, grey matter, white matter, two lateral
/// ventricles and a small dense calcification. Every boundary is a Gaussian-blurred step,
/// 0.5 erfc(d / (σ √2)), of the (first-order) signed distance d to the ellipsoid, with σ
/// = `blur` voxels of the grid. By default σ is one voxel of the grid or of a 128³ grid,
/// whichever is larger: the field is smooth over about a voxel, so a render at any step
/// ≤ 1 shows no terraces, and every size ≥ 128 samples the same continuous head (at
/// 256³ σ is 2 voxels). The skull is 6–7 voxels thick at 128³.
///
/// The label of a point is the last layer whose blurred indicator is ≥ 1/2 there: the
/// ground truth of the volume's anatomy at the same node positions (HeadLabel).
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace ibatm {

/// The head phantom's labels (the values of its label map).
enum HeadLabel : int {
    kHeadAir = 0,
    kHeadSoftTissue = 1,
    kHeadBone = 2,
    kHeadSinus = 3,  ///< the air cavities inside the skull's bone
    kHeadCsf = 4,
    kHeadGreyMatter = 5,
    kHeadWhiteMatter = 6,
    kHeadVentricle = 7,
    kHeadCalcification = 8,
};

/// The label names, indexed by HeadLabel ("air", "soft_tissue", "bone", "sinus", ...).
const std::vector<std::string>& headLabelNames();

/// What the generator writes: the intensity, its label map, or a 0/1 mask of a set of labels.
enum class HeadPhantomOutput { Intensity, Labels, Mask };

struct HeadPhantomOptions {
    double blur = 0.0;          ///< σ of every boundary, in voxels of the grid; 0: the default above
    double noise = 0.0;         ///< standard deviation of additive noise (intensity only)
    uint64_t seed = 1;          ///< of the noise
    HeadPhantomOutput output = HeadPhantomOutput::Intensity;
    std::set<int> structures = {kHeadSinus};  ///< Mask: the labels that are 1
};

/// The blurred intensity (noise-free) at a point of [-1, 1]^3; `sigma` in units of that cube.
/// Air and sinus 0, CSF and ventricles 0.12, soft tissue 0.3, grey matter 0.42, white
/// matter 0.52, bone 0.80 (vault), 0.88 (skull base, face), 0.95 (petrous ridges), calcification 1.
double headPhantomValue(double x, double y, double z, double sigma);
/// The label at a point of [-1, 1]^3 (independent of the blur).
int headPhantomLabel(double x, double y, double z);

/// The noise added to a voxel: a standard normal (Box–Muller of two noiseValue draws).
double headPhantomNoise(uint64_t seed, uint64_t index);

}  // namespace ibatm
