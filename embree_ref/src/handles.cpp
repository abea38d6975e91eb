// Embree object owners and the error record (see isect/embree/handles.h).
#include "isect/embree/handles.h"

#include <utility>

namespace isect::embree {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_?";
}

void ErrorRecord::record(RTCError code, const char* text) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (code_ != RTC_ERROR_NONE) return;
  code_ = code;
  text_ = text ? text : "";
}

void ErrorRecord::check(const char* where) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (code_ == RTC_ERROR_NONE) return;
  const RTCError code = code_;
  std::string message = std::string(where) + ": " + error_name(code) + ": " + text_;
  code_ = RTC_ERROR_NONE;
  text_.clear();
  throw EmbreeError(code, message);
}

namespace {

void on_error(void* user, RTCError code, const char* text) {
  if (code == RTC_ERROR_NONE) return;
  static_cast<ErrorRecord*>(user)->record(code, text);
}

}  // namespace

Device::Device(const char* config) : errors_(std::make_shared<ErrorRecord>()) {
  device_ = rtcNewDevice(config);
  if (!device_) {
    const RTCError code = rtcGetDeviceError(nullptr);
    throw EmbreeError(code, std::string("rtcNewDevice(\"") + (config ? config : "") + "\"): " + error_name(code));
  }
  rtcSetDeviceErrorFunction(device_, on_error, errors_.get());
}

Device::~Device() {
  if (device_) rtcReleaseDevice(device_);
}

Device::Device(Device&& other) noexcept
    : device_(std::exchange(other.device_, nullptr)), errors_(std::move(other.errors_)) {}

Device& Device::operator=(Device&& other) noexcept {
  if (this != &other) {
    if (device_) rtcReleaseDevice(device_);
    device_ = std::exchange(other.device_, nullptr);
    errors_ = std::move(other.errors_);
  }
  return *this;
}

void Device::check(const char* where) const { errors_->check(where); }

Scene::Scene(const Device& device, RTCSceneFlags flags, RTCBuildQuality quality) : errors_(device.errors()) {
  scene_ = rtcNewScene(device.get());
  errors_->check("rtcNewScene");
  rtcSetSceneFlags(scene_, flags);
  rtcSetSceneBuildQuality(scene_, quality);
  errors_->check("rtcSetSceneFlags");
}

Scene::~Scene() {
  if (scene_) rtcReleaseScene(scene_);
}

Scene::Scene(Scene&& other) noexcept
    : scene_(std::exchange(other.scene_, nullptr)), errors_(std::move(other.errors_)) {}

Scene& Scene::operator=(Scene&& other) noexcept {
  if (this != &other) {
    if (scene_) rtcReleaseScene(scene_);
    scene_ = std::exchange(other.scene_, nullptr);
    errors_ = std::move(other.errors_);
  }
  return *this;
}

void Scene::commit() {
  rtcCommitScene(scene_);
  errors_->check("rtcCommitScene");
}

Geometry::Geometry(const Device& device, RTCGeometryType type) : errors_(device.errors()) {
  geometry_ = rtcNewGeometry(device.get(), type);
  errors_->check("rtcNewGeometry");
}

Geometry::~Geometry() {
  if (geometry_) rtcReleaseGeometry(geometry_);
}

Geometry::Geometry(Geometry&& other) noexcept
    : geometry_(std::exchange(other.geometry_, nullptr)), errors_(std::move(other.errors_)) {}

Geometry& Geometry::operator=(Geometry&& other) noexcept {
  if (this != &other) {
    if (geometry_) rtcReleaseGeometry(geometry_);
    geometry_ = std::exchange(other.geometry_, nullptr);
    errors_ = std::move(other.errors_);
  }
  return *this;
}

void Geometry::commit() {
  rtcCommitGeometry(geometry_);
  errors_->check("rtcCommitGeometry");
}

unsigned Geometry::attach(Scene& scene) {
  const unsigned id = rtcAttachGeometry(scene.get(), geometry_);
  errors_->check("rtcAttachGeometry");
  return id;
}

}  // namespace isect::embree
