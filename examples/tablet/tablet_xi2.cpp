#include "tablet_xi2.h"

#include <X11/Xlib.h>
#include <X11/extensions/XInput2.h>

#include <cstring>
#include <vector>

namespace autosculpt::tablet {

using editing::PressureAxis;
using viewer::PenEvent;
using viewer::TabletInput;

bool valuator_value(const unsigned char* mask, int mask_len, const double* values, int number, double& out) {
  if (!mask || !values || number < 0 || number >= 8 * mask_len) return false;
  if (!(mask[number >> 3] & (1u << (number & 7)))) return false;
  int k = 0;  // values are packed: count the set bits below `number`
  for (int i = 0; i < number; ++i)
    if (mask[i >> 3] & (1u << (i & 7))) ++k;
  out = values[k];
  return true;
}

struct Xi2Tablet::Impl {
  Display* dpy = nullptr;
  int opcode = 0;
  std::vector<std::pair<int, PressureAxis>> tablets;  // device id, its pressure axis
  ~Impl() {
    if (dpy) XCloseDisplay(dpy);
  }
  const PressureAxis* axis(int device) const {
    for (const auto& [d, a] : tablets)
      if (d == device) return &a;
    return nullptr;
  }
};

Xi2Tablet::Xi2Tablet() : impl_(std::make_unique<Impl>()) {}
Xi2Tablet::~Xi2Tablet() = default;
int Xi2Tablet::devices() const { return static_cast<int>(impl_->tablets.size()); }

bool Xi2Tablet::open(unsigned long window, TabletInput& input) {
  Impl& m = *impl_;
  m.dpy = XOpenDisplay(nullptr);
  if (!m.dpy) return false;
  int event = 0, error = 0;
  if (!XQueryExtension(m.dpy, "XInputExtension", &m.opcode, &event, &error)) return false;
  int major = 2, minor = 0;
  if (XIQueryVersion(m.dpy, &major, &minor) != Success) return false;
  const Atom pressure = XInternAtom(m.dpy, "Abs Pressure", True);
  if (pressure == None) return false;
  int n = 0;
  XIDeviceInfo* info = XIQueryDevice(m.dpy, XIAllDevices, &n);
  for (int i = 0; i < n; ++i) {
    if (info[i].use != XISlavePointer) continue;
    for (int c = 0; c < info[i].num_classes; ++c) {
      if (info[i].classes[c]->type != XIValuatorClass) continue;
      auto* v = reinterpret_cast<XIValuatorClassInfo*>(info[i].classes[c]);
      if (v->label != pressure) continue;
      PressureAxis a{v->number, v->min, v->max};
      m.tablets.emplace_back(info[i].deviceid, a);
      input.set_axis(info[i].deviceid, a);
    }
  }
  XIFreeDeviceInfo(info);
  if (m.tablets.empty()) return false;
  // This connection's own event mask on the viewer's window: GLFW keeps its
  // core events, we get the tablets' XI2 events.
  std::vector<unsigned char> bits(XIMaskLen(XI_LASTEVENT), 0);
  XISetMask(bits.data(), XI_Motion);
  XISetMask(bits.data(), XI_ButtonPress);
  XISetMask(bits.data(), XI_ButtonRelease);
  std::vector<XIEventMask> masks;
  for (const auto& t : m.tablets) {
    XIEventMask em;
    em.deviceid = t.first;
    em.mask_len = static_cast<int>(bits.size());
    em.mask = bits.data();
    masks.push_back(em);
  }
  XISelectEvents(m.dpy, static_cast<Window>(window), masks.data(), static_cast<int>(masks.size()));
  XFlush(m.dpy);
  return true;
}

int Xi2Tablet::poll(TabletInput& input) {
  Impl& m = *impl_;
  if (!m.dpy) return 0;
  int handled = 0;
  while (XPending(m.dpy) > 0) {
    XEvent ev;
    XNextEvent(m.dpy, &ev);
    XGenericEventCookie* cookie = &ev.xcookie;
    if (cookie->type != GenericEvent || cookie->extension != m.opcode || !XGetEventData(m.dpy, cookie)) continue;
    const int type = cookie->evtype;
    if (type == XI_Motion || type == XI_ButtonPress || type == XI_ButtonRelease) {
      const auto* d = static_cast<const XIDeviceEvent*>(cookie->data);
      const PressureAxis* a = m.axis(d->sourceid);
      if (!a) a = m.axis(d->deviceid);
      PenEvent e;
      e.kind = type == XI_Motion ? PenEvent::Kind::Move
               : type == XI_ButtonPress ? PenEvent::Kind::Down : PenEvent::Kind::Up;
      e.x = d->event_x;
      e.y = d->event_y;
      e.device = a ? (m.axis(d->sourceid) ? d->sourceid : d->deviceid) : d->sourceid;
      if (a)
        e.has_pressure = valuator_value(d->valuators.mask, d->valuators.mask_len, d->valuators.values, a->number,
                                        e.raw_pressure);
      if (type == XI_Motion || d->detail == 1) {
        input.on_pen_event(e);
        ++handled;
      }
    }
    XFreeEventData(m.dpy, cookie);
  }
  return handled;
}

}  // namespace autosculpt::tablet
