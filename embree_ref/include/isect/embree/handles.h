// isect/embree/handles.h — move-only owners of Embree 3 objects (device, scene, geometry).
//
// Embree reports errors through a per-device callback and an error code; it never throws. The
// callback here only records the first error (code and text) and every wrapper call that can fail
// checks that record as soon as control is back from Embree and throws EmbreeError. Throwing from
// inside the callback itself would unwind through Embree's C API frames, which Embree does not
// promise to survive. Ray queries (rtcIntersect*, rtcOccluded*) set no error codes (Embree skips
// the checks for speed), so a query is checked only for errors its callbacks recorded.
//
//   isect::embree::Device device("threads=1");
//   isect::embree::Scene scene(device);
//   isect::embree::Geometry geom(device, RTC_GEOMETRY_TYPE_USER);
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace isect::embree {

/// An Embree error turned into an exception: what() is "<where>: <RTC_ERROR_…>: <Embree's text>".
class EmbreeError : public std::runtime_error {
 public:
  EmbreeError(RTCError code, const std::string& message) : std::runtime_error(message), code_(code) {}
  /// The Embree error code.
  RTCError code() const { return code_; }

 private:
  RTCError code_;
};

/// "RTC_ERROR_INVALID_ARGUMENT", …
const char* error_name(RTCError code);

/// The first error Embree reported since the last check; shared by a device and everything made
/// from it so the record outlives whichever wrapper is destroyed first.
class ErrorRecord {
 public:
  /// Stores the error unless one is already pending (the first error is the informative one).
  void record(RTCError code, const char* text);
  /// Throws EmbreeError naming `where` if an error is pending (and clears it); else does nothing.
  void check(const char* where);

 private:
  std::mutex mutex_;
  RTCError code_ = RTC_ERROR_NONE;
  std::string text_;
};

/// Owns one RTCDevice with the error callback installed.
class Device {
 public:
  /// `config` is Embree's configuration string ("threads=1,verbose=0", …); nullptr or "" for defaults.
  /// Throws EmbreeError if Embree cannot create the device (bad config, unsupported CPU).
  explicit Device(const char* config = nullptr);
  ~Device();
  Device(Device&& other) noexcept;
  Device& operator=(Device&& other) noexcept;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  RTCDevice get() const { return device_; }
  /// Throws EmbreeError if Embree reported an error since the last check.
  void check(const char* where) const;
  const std::shared_ptr<ErrorRecord>& errors() const { return errors_; }

 private:
  RTCDevice device_ = nullptr;
  std::shared_ptr<ErrorRecord> errors_;
};

/// Owns one RTCScene.
class Scene {
 public:
  /// A new scene with the given flags (RTC_SCENE_FLAG_ROBUST, …) and build quality.
  Scene(const Device& device, RTCSceneFlags flags = RTC_SCENE_FLAG_NONE,
        RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM);
  ~Scene();
  Scene(Scene&& other) noexcept;
  Scene& operator=(Scene&& other) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  RTCScene get() const { return scene_; }
  /// rtcCommitScene, then the error check (builds the BVH; bounds callbacks run here).
  void commit();
  /// Throws EmbreeError if Embree reported an error since the last check.
  void check(const char* where) const { errors_->check(where); }

 private:
  RTCScene scene_ = nullptr;
  std::shared_ptr<ErrorRecord> errors_;
};

/// Owns one RTCGeometry (the scene it is attached to holds its own reference).
class Geometry {
 public:
  Geometry(const Device& device, RTCGeometryType type);
  ~Geometry();
  Geometry(Geometry&& other) noexcept;
  Geometry& operator=(Geometry&& other) noexcept;
  Geometry(const Geometry&) = delete;
  Geometry& operator=(const Geometry&) = delete;

  RTCGeometry get() const { return geometry_; }
  /// rtcCommitGeometry, then the error check.
  void commit();
  /// rtcAttachGeometry: returns the geometry id Embree assigned in `scene`.
  unsigned attach(Scene& scene);
  /// Throws EmbreeError if Embree reported an error since the last check.
  void check(const char* where) const { errors_->check(where); }

 private:
  RTCGeometry geometry_ = nullptr;
  std::shared_ptr<ErrorRecord> errors_;
};

}  // namespace isect::embree
