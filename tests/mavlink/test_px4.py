"""The simulated vehicles' commander follows PX4's offboard rules."""

from tetherlift.mavlink.px4 import (
    FORCE_DISARM,
    AutoMode,
    Flight,
    MainMode,
    OffboardVehicle,
    custom_mode,
    decode_custom_mode,
)


def test_px4s_custom_mode_packs_the_main_mode_and_the_sub_mode():
    assert custom_mode(MainMode.OFFBOARD) == 6 << 16
    assert decode_custom_mode(custom_mode(MainMode.AUTO, AutoMode.LAND)) == (4, 6)


def test_arming_and_offboard_are_refused_until_setpoints_stream():
    vehicle = OffboardVehicle(stream_timeout_s=0.5)
    assert not vehicle.arm(0.0, True)
    assert not vehicle.set_mode(0.0, MainMode.OFFBOARD)
    vehicle.setpoint(1.0, Flight.OFFBOARD_ATTITUDE)
    assert vehicle.set_mode(1.1, MainMode.OFFBOARD)
    assert vehicle.arm(1.2, True)
    assert vehicle.flight == Flight.OFFBOARD_ATTITUDE
    vehicle.setpoint(1.3, Flight.OFFBOARD_POSITION)
    assert vehicle.flight == Flight.OFFBOARD_POSITION
    # a stream that stopped 0.5 s ago is no stream
    fresh = OffboardVehicle(stream_timeout_s=0.5)
    fresh.setpoint(0.0, Flight.OFFBOARD_ATTITUDE)
    assert not fresh.arm(0.5, True)


def test_a_lost_stream_holds_then_lands_then_disarms_on_the_ground():
    vehicle = OffboardVehicle(stream_timeout_s=0.5, hold_s=2.0)
    vehicle.setpoint(0.0, Flight.OFFBOARD_ATTITUDE)
    vehicle.set_mode(0.0, MainMode.OFFBOARD)
    vehicle.arm(0.0, True)
    vehicle.setpoint(1.0, Flight.OFFBOARD_ATTITUDE)
    vehicle.tick(1.4, landed=False)
    assert vehicle.flight == Flight.OFFBOARD_ATTITUDE
    vehicle.tick(1.5, landed=False)
    assert vehicle.flight == Flight.HOLD
    assert decode_custom_mode(vehicle.custom_mode) == (MainMode.AUTO, AutoMode.LOITER)
    vehicle.tick(3.4, landed=False)
    assert vehicle.flight == Flight.HOLD
    vehicle.tick(3.5, landed=False)
    assert vehicle.flight == Flight.LAND
    vehicle.tick(9.0, landed=True)
    assert not vehicle.armed and vehicle.flight == Flight.DISARMED


def test_disarming_in_the_air_needs_force():
    vehicle = OffboardVehicle()
    vehicle.setpoint(0.0, Flight.OFFBOARD_ATTITUDE)
    vehicle.arm(0.0, True)
    assert vehicle.flight == Flight.HOLD  # armed outside offboard: it holds where it is
    assert not vehicle.arm(0.1, False, landed=False)
    assert vehicle.armed
    assert vehicle.arm(0.2, False, force=True, landed=False)
    assert not vehicle.armed
    assert FORCE_DISARM == 21196
