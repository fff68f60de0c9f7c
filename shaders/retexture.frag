#version 400 core
// The live re-texturing preview: renderFrame (core/retexture/RenderJob.cpp) on the GPU, then the
// viewer's OCIO display transform: the new cloth (newCloth), its motion blur (motionBlurred) and
// grain (grainNoise), which the preview adds in display values where the render adds it in the
// clip's (the same where both are sRGB). The texture lookup follows FabricTexture::lookup exactly:
// the footprint's anisotropy limited like kMaxAnisotropy, then OpenImageIO's elliptical filter
// (minor axis picks the MIP level, Gaussian-weighted bilinear probes along the major axis).

uniform sampler2D frameLinear;   // RGB: the frame in the config's scene-linear space
uniform sampler2D shadingMap;    // RGB: the garment's shading (the light's colour in it)
uniform sampler2D uvMap;         // RG: cloth position (map pixels of arc length)
uniform sampler2D footprints;    // RGBA: du/dx, du/dy, dv/dx, dv/dy (0: point sample)
uniform sampler2D inside;        // R: distance to the garment's edge (0 outside), G: holdout
uniform sampler2D edgeMap;       // RGB: what lies behind the cloth at its edge, A: its coverage
uniform sampler2D motionMap;     // RG: the garment's motion in pixels per frame (with a shutter)
uniform sampler2D fabricAtlas;   // the texture's MIP levels side by side (linear RGBA, premultiplied)
uniform int levelCount;
uniform ivec4 levels[24];        // per level: x, y of its corner in the atlas, width, height
uniform int wrapMode;            // 0 periodic, 1 clamp, 2 black (decal)
uniform float coordinateMap[6];  // FabricTexture::coordinateMap
uniform float cmPerPixel;
uniform float featherPixels;
uniform float maxAnisotropy;
uniform float opacity;           // of the result over the frame, in display space
uniform int imageHeight;
uniform int imageWidth;
uniform float shutter;           // the share of the frame interval it is open (0: no blur)
uniform vec3 grainSigma;         // grain per channel, added in display values (0: none)
uniform int frameIndex;          // seeds the grain

out vec4 fragColor;

// OCIO_DISPLAY_SHADER: the display transform's GLSL goes here (vec4 OCIODisplay(vec4)).

vec4 texel(int level, ivec2 p) {
  ivec4 l = levels[level];
  if (wrapMode == 0) {
    p -= l.zw * ivec2(floor(vec2(p) / vec2(l.zw)));  // GLSL's % is undefined for negative values
  } else if (wrapMode == 1) {
    p = clamp(p, ivec2(0), l.zw - 1);
  } else if (any(lessThan(p, ivec2(0))) || any(greaterThanEqual(p, l.zw))) {
    return vec4(0.0);
  }
  return texelFetch(fabricAtlas, l.xy + p, 0);
}

vec4 bilinear(int level, vec2 st) {
  vec2 xy = st * vec2(levels[level].zw) - 0.5;
  ivec2 i = ivec2(floor(xy));
  vec2 f = xy - vec2(i);
  return mix(mix(texel(level, i), texel(level, i + ivec2(1, 0)), f.x),
             mix(texel(level, i + ivec2(0, 1)), texel(level, i + ivec2(1, 1)), f.x), f.y);
}

// Widens the narrow side of the footprint (columns d(s,t)/dx, d(s,t)/dy) to at most maxAnisotropy.
void limitAnisotropy(inout vec2 dx, inout vec2 dy) {
  float e = (dx.x + dy.y) * 0.5, f = (dx.x - dy.y) * 0.5, g = (dx.y + dy.x) * 0.5, h = (dx.y - dy.x) * 0.5;
  float q = length(vec2(e, h)), r = length(vec2(f, g));
  float s1 = q + r, s2 = abs(q - r);
  if (s1 <= 0.0 || s2 * maxAnisotropy >= s1) return;
  float a1 = atan(g, f), a2 = atan(h, e);
  float a = (a2 + a1) * 0.5, b = (a2 - a1) * 0.5;
  float narrow = q >= r ? s1 / maxAnisotropy : -s1 / maxAnisotropy;
  float m00 = cos(a) * s1, m01 = -sin(a) * narrow, m10 = sin(a) * s1, m11 = cos(a) * narrow;
  dx = vec2(m00 * cos(b) + m01 * sin(b), m10 * cos(b) + m11 * sin(b));
  dy = vec2(-m00 * sin(b) + m01 * cos(b), -m10 * sin(b) + m11 * cos(b));
}

vec4 anisotropicLookup(vec2 st, vec2 dx, vec2 dy) {
  limitAnisotropy(dx, dy);
  if (dot(dx, dx) < 1e-16 && dot(dy, dy) < 1e-16) {  // a point sample
    dx = vec2(1e-8, 0.0);
    dy = vec2(0.0, 1e-8);
  }
  float A = dx.y * dx.y + dy.y * dy.y, B = -2.0 * (dx.x * dx.y + dy.x * dy.y), C = dx.x * dx.x + dy.x * dy.x;
  float root = length(vec2(A - C, B));
  float major = min(sqrt(max(0.0, (A + C + root) * 0.5)), 1000.0);
  float minor = min(sqrt(max(0.0, (A + C - root) * 0.5)), 1000.0);
  float theta = atan(B, A - C) * 0.5 + 1.5707963;
  float aspect = minor > 0.0 ? clamp(major / minor, 1.0, 1e6) : 1e6;
  int level0 = -1, level1 = -1;
  float weight0 = 0.0, weight1 = 0.0;
  for (int m = 0; m < levelCount; ++m) {
    float width = minor * float(min(levels[m].z, levels[m].w));
    if (width <= 1.0) {
      level0 = m - 1;
      level1 = m;
      float blend = clamp(2.0 * width - 1.0, 0.0, 1.0);
      weight0 = 1.0 - blend;
      weight1 = blend;
      break;
    }
  }
  if (level1 < 0) {
    level0 = level1 = levelCount - 1;
    weight0 = 1.0, weight1 = 0.0;
  } else if (level0 < 0) {
    level0 = level1 = 0;
    weight0 = 1.0, weight1 = 0.0;
    float finest = float(max(levels[0].z, levels[0].w));
    if (minor * finest < 0.5) aspect = clamp(major * finest * 2.0, 1.0, 32.0);
  }
  float span = 2.0 * (major - minor);
  vec2 axis = vec2(cos(theta), sin(theta)) * span * 0.5;
  int samples = max(1, int(2.0 * aspect - 1.0));
  float scale = major / span;
  float total = 0.0;
  vec4 sum = vec4(0.0);
  for (int i = 0; i < samples; ++i) {
    float position = samples == 1 ? 0.0 : samples == 2 ? (i == 0 ? -0.5 : 0.5) : 2.0 * (float(i) + 0.5) / float(samples) - 1.0;
    float x = position * scale;
    float w = samples <= 2 ? 1.0 : exp(-2.0 * x * x);
    vec2 p = st + position * axis;
    vec4 probe = weight0 * bilinear(level0, p);
    if (weight1 > 0.0) probe += weight1 * bilinear(level1, p);
    sum += w * probe;
    total += w;
  }
  return sum / total;
}

// The new cloth at pixel p, premultiplied by its weight (compositeWeight), and the weight.
vec4 clothAt(ivec2 p) {
  vec2 edge = texelFetch(inside, p, 0).rg;
  if (edge.r <= 0.0) return vec4(0.0);
  // A pixel next to the edge is 1 px from it: it gets 1 / (feather + 1) rather than 0.
  float a = featherPixels > 0.0 ? min(1.0, edge.r / (featherPixels + 1.0)) : 1.0;
  a = max(a, texelFetch(edgeMap, p, 0).a);
  a *= 1.0 - clamp(edge.g, 0.0, 1.0);
  if (a <= 0.0) return vec4(0.0);
  vec2 uv = cmPerPixel * texelFetch(uvMap, p, 0).rg;
  vec4 J = cmPerPixel * texelFetch(footprints, p, 0);  // du/dx, du/dy, dv/dx, dv/dy
  mat2 M = mat2(coordinateMap[0], coordinateMap[3], coordinateMap[1], coordinateMap[4]);
  vec2 st = M * uv + vec2(coordinateMap[2], coordinateMap[5]);
  vec2 dx = M * vec2(J.x, J.z), dy = M * vec2(J.y, J.w);
  vec4 fabric = anisotropicLookup(st, dx, dy);
  vec3 shading = texelFetch(shadingMap, p, 0).rgb;
  vec3 linear = texelFetch(frameLinear, p, 0).rgb;
  return vec4(a * (shading * fabric.rgb + (1.0 - fabric.a) * linear), a);  // a decal over the cloth
}

// grainNoise of core/prepare/Grain.cpp, bit for bit in its hash.
uint pcgHash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

float grainNoise(uint frame, uint x, uint y, uint channel) {
  uint h1 = pcgHash(x + pcgHash(y + pcgHash(frame * 4u + channel)));
  uint h2 = pcgHash(h1);
  float u1 = (float(h1 >> 8u) + 1.0) / 16777216.0, u2 = float(h2 >> 8u) / 16777216.0;
  return sqrt(-2.0 * log(u1)) * cos(6.2831853 * u2);
}

void main() {
  ivec2 p = ivec2(int(gl_FragCoord.x), imageHeight - 1 - int(gl_FragCoord.y));
  vec3 linear = texelFetch(frameLinear, p, 0).rgb;
  vec4 cloth = clothAt(p);
  if (shutter > 0.0) {
    // motionBlurred: the points that pass over p while the shutter is open, one pixel apart.
    vec2 v = texelFetch(motionMap, p, 0).rg;
    float len = shutter * length(v);
    if (len >= 1.0) {
      int taps = min(33, int(ceil(len)) + 1);
      cloth = vec4(0.0);
      for (int k = 0; k < taps; ++k) {
        float tau = shutter * (float(k) / float(taps - 1) - 0.5);
        ivec2 q = clamp(ivec2(round(vec2(p) - tau * v)), ivec2(0), ivec2(imageWidth, imageHeight) - 1);
        cloth += clothAt(q) / float(taps);
      }
    }
  }
  vec3 result = cloth.a > 0.0 ? cloth.rgb + (1.0 - cloth.a) * texelFetch(edgeMap, p, 0).rgb : linear;
  vec3 shown = OCIODisplay(vec4(result, 1.0)).rgb;
  if (cloth.a > 0.0 && any(greaterThan(grainSigma, vec3(0.0)))) {
    uvec2 u = uvec2(p);
    uint f = uint(frameIndex);
    shown += cloth.a * grainSigma *
             vec3(grainNoise(f, u.x, u.y, 0u), grainNoise(f, u.x, u.y, 1u), grainNoise(f, u.x, u.y, 2u));
  }
  vec3 frame = OCIODisplay(vec4(linear, 1.0)).rgb;
  fragColor = vec4(clamp(mix(frame, shown, opacity), 0.0, 1.0), 1.0);
}
