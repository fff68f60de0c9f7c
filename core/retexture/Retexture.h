#pragma once

#include "clip/UvMap.h"
#include "io/Image.h"
#include "retexture/FabricTexture.h"

namespace weft {

// The functions that make a frame-sized image take `storage`, an image they may reuse (one of an
// earlier frame's: Image::reusing), so that a clip's render allocates none of them again.

//! Each garment pixel's distance to the nearest pixel outside it (mask >= 0.5 and a valid UV map;
//! 0 outside), what the composite's feather is measured in. 1 channel.
Image insideDistance(const Image& mask, const UvMap& uv, Image storage = {});

//! How wide the band inside the garment's edge is that garmentEdge describes.
constexpr int kEdgePixels = 3;

//! The garment's edge as the composite blends it (docs/retexture.md, "The edge"), so that the
//! feather does not keep the old cloth's colour: for each garment pixel within kEdgePixels of the
//! edge, what lies behind the cloth there (the nearest background pixel at least 2 px outside the
//! garment) and how much of the pixel the cloth covers, from where its colour lies between that
//! background and the nearest cloth at least kEdgePixels inside (0 where the two are too alike to
//! tell). `inside` is the frame's insideDistance. The coverage is measured on the frame as stored
//! (`stored`, the file's own values), so that it is the same under any OCIO config. RGBA: the
//! background's linear RGB (from `linear`) and the coverage; elsewhere the frame and 0.
Image garmentEdge(const Image& linear, const Image& stored, const Image& inside,
                  Image storage = {});

//! The garment's weight in the composite: the mask feathered inside the garment over
//! `featherPixels` (`inside`, insideDistance: distance to the nearest non-garment pixel, 0 where
//! the mask or the UV map leave no garment), raised to the cloth's coverage where `edge`
//! (garmentEdge) is given, times 1 - holdout where an occluder mask is given. 1 channel.
Image compositeWeight(const Image& inside, const Image* holdout, double featherPixels,
                      const Image* edge = nullptr, Image storage = {});

//! The placed texture (linear RGBA, premultiplied) at pixel (x, y) of `uv`, filtered over the
//! pixel's footprint on the cloth (the map's Jacobian by central differences, `maxStep` as
//! eval/UvMap's seamStep; a point sample where the map has no neighbours).
void placedTexture(const UvMap& uv, int x, int y, float maxStep,
                   const FabricTexture::Sampler& texture, double cmPerPixel, float rgba[4]);

//! Each pixel's footprint on the cloth, the map's Jacobian as placedTexture takes it (du/dx, du/dy,
//! dv/dx, dv/dy, in the map's pixels of arc length; 0 where it has no neighbours). 4 channels.
Image uvFootprints(const UvMap& uv);

//! The new cloth of one frame as a layer to composite (docs/method.md, "Re-texturing"): the new
//! albedo T(g(x)) (looked up with the pixel's footprint from the map's Jacobian) times the frame's
//! shading, a decal's alpha blending it over the old cloth, premultiplied by `weight`; linear RGBA
//! with A = weight. `linear` is the frame (RGB, linear), `shading` its shading (1 channel, or 3
//! for a coloured light), `uv` its map in pixels of arc length, `cmPerPixel` the cloth's scale.
Image newCloth(const Image& linear, const Image& shading, const UvMap& uv, const Image& weight,
               const FabricTexture& texture, double cmPerPixel, Image storage = {});

//! `cloth` (newCloth, premultiplied RGBA) over the frame: RGB + (1 - A) times what lies behind,
//! the frame `linear` or, with `edge` (garmentEdge), the background behind the old cloth at its
//! edge. Pixels where A is 0 are the frame's, unchanged. RGB.
Image clothOver(const Image& cloth, const Image& linear, const Image* edge = nullptr);

//! clothOver at pixel p (row-major) alone, where the cloth covers it (A > 0): the frame's
//! channels (linear.channels of them) into `out`.
void clothOverAt(const Image& cloth, const Image& linear, const Image* edge, size_t p, float* out);

//! newCloth over the frame (clothOver): one frame re-textured, in linear light.
Image retexturedGarment(const Image& linear, const Image& shading, const UvMap& uv,
                        const Image& weight, const FabricTexture& texture, double cmPerPixel,
                        const Image* edge = nullptr);

//! How the cloth moves at each pixel of frame t, from the fitted maps themselves: the new texture
//! moves with them, so their motion is the one its blur follows. Where the cloth at a pixel of
//! `at` is in `next` (the map of t + 1) and came from in `previous` (t - 1): the point of the
//! same UV and chart, found by Newton steps on that map's Jacobian from the pixel itself. Half the
//! difference of the two, or the one found; either may be null (the clip's ends). 3 channels:
//! pixels per frame, and 1 where it was found.
Image clothMotion(const UvMap* previous, const UvMap& at, const UvMap* next);

//! The garment's motion as the blur takes it: `motion` (clothMotion) averaged over the garment
//! where it was found, with a Gaussian of 3 px, and carried from the nearest garment pixel to the
//! pixels outside it, which the moving cloth sweeps. `inside` is the frame's insideDistance. 2
//! channels, pixels per frame.
Image garmentMotion(const Image& motion, const Image& inside);

//! `layer` (premultiplied RGBA) as a shutter open for `shutter` of the frame interval, centred on
//! the frame, records it: at each pixel the mean of the layer at the points that pass over it
//! while the shutter is open, along the pixel's own `motion` (pixels per frame), in nearest-pixel
//! taps about one pixel apart (at most 33). `layer` itself where the path is shorter than a
//! pixel. The GPU preview blurs the same way.
Image motionBlurred(const Image& layer, const Image& motion, double shutter);

}  // namespace weft
