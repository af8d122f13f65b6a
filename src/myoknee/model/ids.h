// Typed indices into the Model's arrays (habit 8: no bare ints or strings in the core).
#pragma once

namespace myoknee::model {

template <class Tag>
struct Id {
  int value = -1;
  constexpr bool valid() const { return value >= 0; }
  constexpr bool operator==(const Id& o) const { return value == o.value; }
  constexpr explicit operator int() const { return value; }
};
using BodyId = Id<struct BodyTag>;          ///< 0 is ground
using CoordinateId = Id<struct CoordinateTag>;
using MarkerId = Id<struct MarkerTag>;
using MuscleId = Id<struct MuscleTag>;      ///< into Model::muscles()
using ActuatorId = Id<struct ActuatorTag>;  ///< into Model::actuators() (the CoordinateActuators)
using ContactId = Id<struct ContactTag>;    ///< into Model::contacts() (the articular contact pairs)

}  // namespace myoknee::model
