-- Wireshark dissector of the HIL radio link (docs/radio-protocol.md, format version 1) for captures of
-- link type USER0 (147), such as a run's radio.pcapng (docs/radio-debugging.md).
--
--   tshark -X lua_script:harness/radio/wireshark/hil_radio.lua -r radio.pcapng
--   (or copy this file into Wireshark's personal Lua plugins folder)
--
-- Each frame is searched for packets as the PC's receiver searches its stream: uplink packets (sync
-- EB 90: samples, status, acknowledgements) and downlink commands (sync 14 6F). Every field is shown,
-- the CRC-16 is verified, the 12-bit codes are shown with their value in units, and the sequence numbers
-- of the uplink are followed frame after frame, per interface, with the receiver's verdicts (gap,
-- duplicate, old, reboot) as expert info. A packet that runs past the end of its frame is shown as
-- truncated: the receiver, which sees the interface as one stream, rejects it at its CRC instead.
--
-- Units: the nominal conversion of the receiver (harness/radio, NominalConversion) with the values of the
-- `paper` device profile (virtual-device/profiles/paper.yaml): 12-bit ADC, 5.0 V reference, amplifier
-- gain 10 around 2.5 V; accelerometers 100 mV/g, null and reference 2.5 V; gyroscopes 0.67 mV/(deg/s),
-- null and reference 1.35 V; LM335 10 mV/K, null and reference 2.98 V at 25 °C. Another profile needs
-- these numbers changed (the preferences below).

local hil = Proto("hil_radio", "HIL radio link")

local TYPE_NAMES = { [1] = "samples", [2] = "status", [3] = "ack" }
local COMMAND_NAMES = { [8] = "start", [9] = "stop", [10] = "set_scan_period", [11] = "read_nvm",
                        [12] = "write_nvm", [13] = "reset", [14] = "watchdog_test" }
local ACK_STATUS = { [0] = "ok", [1] = "unknown_command", [2] = "bad_length", [3] = "bad_argument",
                     [4] = "refused", [5] = "nvm_error", [6] = "hal_error" }
local RESET_CAUSE = { [0] = "power_on", [1] = "watchdog", [2] = "software", [3] = "brown_out" }
local CHANNELS = { "acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "temp" }
local UNITS = { "m_s2", "m_s2", "m_s2", "deg_s", "deg_s", "deg_s", "c" }

local f = hil.fields
f.sync = ProtoField.uint16("hil_radio.sync", "Sync word", base.HEX)
f.direction = ProtoField.string("hil_radio.direction", "Direction")
f.version = ProtoField.uint8("hil_radio.version", "Format version", base.DEC, nil, 0xF0)
f.type = ProtoField.uint8("hil_radio.type", "Type", base.DEC, TYPE_NAMES, 0x0F)
f.type_name = ProtoField.string("hil_radio.type_name", "Type name")
f.length = ProtoField.uint8("hil_radio.length", "Payload length N")
f.sequence = ProtoField.uint16("hil_radio.sequence", "Sequence number")
f.device_time = ProtoField.uint32("hil_radio.device_time_us", "Device time (µs, raw)")
f.offset = ProtoField.uint64("hil_radio.offset", "Offset in the interface's stream")
f.crc = ProtoField.uint16("hil_radio.crc", "CRC-16", base.HEX)
f.crc_computed = ProtoField.uint16("hil_radio.crc_computed", "CRC-16 computed", base.HEX)
f.crc_status = ProtoField.string("hil_radio.crc_status", "CRC status")
f.verdict = ProtoField.string("hil_radio.verdict", "Receiver's verdict")
f.missing = ProtoField.uint32("hil_radio.missing_before", "Sequence numbers missing before")
f.skipped = ProtoField.uint64("hil_radio.skipped_before", "Bytes skipped before (resync)")
f.truncated = ProtoField.uint32("hil_radio.truncated_bytes", "Bytes of the packet in this frame")
f.scan_count = ProtoField.uint8("hil_radio.scan_count", "Scan count k")
f.scan_period = ProtoField.uint16("hil_radio.scan_period_us", "Scan period (µs)")
f.code = ProtoField.uint16("hil_radio.code", "Code")
f.padding = ProtoField.uint8("hil_radio.padding", "Padding nibble", base.HEX)
f.payload_status = ProtoField.string("hil_radio.payload_status", "Payload")
for i, name in ipairs(CHANNELS) do
  f["code_" .. name] = ProtoField.uint16("hil_radio.code." .. name, name .. " code")
  f["unit_" .. name] = ProtoField.double("hil_radio." .. name .. "_" .. UNITS[i], name .. " (" .. UNITS[i] .. ")")
end
local STATUS_FIELDS = {
  { "packets_sent", 4 }, { "tx_overflows", 4 }, { "adc_overruns", 4 }, { "fault_flags", 2 },
  { "last_temperature_code", 2 }, { "firmware_version_major", 1 }, { "firmware_version_minor", 1 },
  { "uptime_ms", 4 }, { "battery_mv", 2 }, { "commands_received", 4 }, { "commands_rejected", 4 },
  { "resets", 2 }, { "reset_cause", 1 }, { "state", 1 }, { "scan_period_us", 2 }, { "dac_x", 1 },
  { "dac_y", 1 }, { "dac_z", 1 }, { "sample_packets_in_interval", 2 }, { "sample_crc32", 4 } }
for _, spec in ipairs(STATUS_FIELDS) do
  local ctor = ({ ProtoField.uint8, ProtoField.uint16, nil, ProtoField.uint32 })[spec[2]]
  local base_ = (spec[1] == "fault_flags" or spec[1] == "sample_crc32") and base.HEX or base.DEC
  f["status_" .. spec[1]] = ctor("hil_radio.status." .. spec[1], spec[1], base_,
                                 spec[1] == "reset_cause" and RESET_CAUSE or nil)
end
f.boot_marker = ProtoField.bool("hil_radio.status.boot_marker", "Boot marker")
f.transmitting = ProtoField.bool("hil_radio.status.transmitting", "Transmitting")
f.ack_sequence = ProtoField.uint16("hil_radio.ack.command_sequence", "Command sequence number")
f.ack_type = ProtoField.uint8("hil_radio.ack.command_type", "Command type", base.HEX, COMMAND_NAMES)
f.ack_status = ProtoField.uint8("hil_radio.ack.status", "Status", base.DEC, ACK_STATUS)
f.ack_offset = ProtoField.uint16("hil_radio.ack.nvm_offset", "NVM offset")
f.ack_data = ProtoField.bytes("hil_radio.ack.nvm_data", "NVM data")
f.cmd_type = ProtoField.uint8("hil_radio.command.type", "Command type", base.HEX, COMMAND_NAMES, 0x0F)
f.cmd_sequence = ProtoField.uint16("hil_radio.command.sequence", "Command sequence number")
f.cmd_payload = ProtoField.bytes("hil_radio.command.payload", "Command payload")
f.cmd_period = ProtoField.uint16("hil_radio.command.scan_period_us", "Scan period (µs)")
f.cmd_offset = ProtoField.uint16("hil_radio.command.nvm_offset", "NVM offset")
f.cmd_nvm_length = ProtoField.uint8("hil_radio.command.nvm_length", "NVM length")
f.cmd_key = ProtoField.uint8("hil_radio.command.key", "Key", base.HEX)

local e = {
  crc = ProtoExpert.new("hil_radio.crc_bad", "CRC-16 mismatch", expert.group.CHECKSUM, expert.severity.ERROR),
  gap = ProtoExpert.new("hil_radio.gap", "Sequence gap", expert.group.SEQUENCE, expert.severity.WARN),
  duplicate = ProtoExpert.new("hil_radio.duplicate", "Duplicate packet", expert.group.SEQUENCE, expert.severity.WARN),
  old = ProtoExpert.new("hil_radio.old", "Old packet (behind the last one)", expert.group.SEQUENCE, expert.severity.WARN),
  reboot = ProtoExpert.new("hil_radio.reboot", "The firmware booted", expert.group.SEQUENCE, expert.severity.NOTE),
  truncated = ProtoExpert.new("hil_radio.truncated", "Packet runs past the end of the frame", expert.group.MALFORMED, expert.severity.WARN),
  header = ProtoExpert.new("hil_radio.header_rejected", "Sync word with an impossible header", expert.group.MALFORMED, expert.severity.NOTE),
  payload = ProtoExpert.new("hil_radio.payload_rejected", "Payload disagrees with itself", expert.group.MALFORMED, expert.severity.ERROR),
}
hil.experts = { e.crc, e.gap, e.duplicate, e.old, e.reboot, e.truncated, e.header, e.payload }

-- The unit conversion (see the head of this file), in the profile's display units.
hil.prefs.adc_reference_v = Pref.string("ADC reference (V)", "5.0", "the profile's adc.reference_v")
local function code_to_unit(channel, code)
  local adc_v = (code + 0.5) * tonumber(hil.prefs.adc_reference_v) / 4096
  local chain_v = (adc_v - 2.5) / 10  -- amplifier: gain 10 around its 2.5 V output middle
  if channel <= 3 then return chain_v / (0.1 / 9.80665) end      -- 100 mV/g, m/s²
  if channel <= 6 then return chain_v / 0.67e-3 end              -- 0.67 mV/(deg/s), deg/s
  return chain_v / 0.010 + 25                                     -- 10 mV/K at 25 °C, °C
end

local function crc16(tvb, offset, length)
  local crc = 0xFFFF
  for i = offset, offset + length - 1 do
    crc = bit32.bxor(crc, bit32.lshift(tvb(i, 1):uint(), 8))
    for _ = 1, 8 do
      if bit32.band(crc, 0x8000) ~= 0 then
        crc = bit32.band(bit32.bxor(bit32.lshift(crc, 1), 0x1021), 0xFFFF)
      else
        crc = bit32.band(bit32.lshift(crc, 1), 0xFFFF)
      end
    end
  end
  return crc
end

local function sample_payload_bytes(k) return 3 + math.floor((k * 7 * 3 + 1) / 2) end
local SCANS_BY_LENGTH = {}
for k = 1, 24 do SCANS_BY_LENGTH[sample_payload_bytes(k)] = k end

local function uplink_header_ok(vt, n)
  if bit32.rshift(vt, 4) ~= 1 then return false end
  local t = bit32.band(vt, 0x0F)
  if t == 1 then return SCANS_BY_LENGTH[n] ~= nil end
  if t == 2 then return n == 47 end
  if t == 3 then return n == 4 or (n >= 7 and n <= 70) end
  return false
end

-- Per interface: the receiver's sequence state, and per frame the results of the first pass (the
-- verdicts depend on the frames before, so they are computed once, in order, and kept).
local streams = {}
local results = {}
local interface_field = Field.new("frame.interface_id")

function hil.init()
  streams = {}
  results = {}
end

local function stream_of(id)
  local s = streams[id]
  if not s then
    s = { bytes = 0, accepted_end = 0, have_previous = false, previous = 0, status = nil }
    streams[id] = s
  end
  return s
end

-- The receiver's verdict for an accepted uplink packet (docs/radio-protocol.md, "Sequence numbers",
-- "Reboots"), updating the stream's state.
local function judge(s, seq, boot_info)
  local verdict, missing = "first", 0
  local boot = false
  if boot_info then
    boot = boot_info.marker or (s.status ~= nil and (boot_info.resets ~= s.status.resets or boot_info.uptime < s.status.uptime))
  end
  if s.have_previous then
    local d = (seq - s.previous) % 65536
    local forward = d >= 1 and d <= 32768
    if d == 0 then return "duplicate", 0 end
    if not forward and not boot then return "old", 0 end
    if forward then missing = d - 1 end
    if boot then verdict = "reboot" elseif d == 1 then verdict = "next" else verdict = "gap" end
  end
  if boot_info then s.status = { resets = boot_info.resets, uptime = boot_info.uptime } end
  s.have_previous = true
  s.previous = seq
  return verdict, missing
end

local function add_samples(tree, tvb, at, n)
  local k = tvb(at, 1):uint()
  tree:add(f.scan_count, tvb(at, 1))
  tree:add_le(f.scan_period, tvb(at + 1, 2))
  if SCANS_BY_LENGTH[n] ~= k then
    tree:add(f.payload_status, "scan count disagrees with the length"):add_proto_expert_info(e.payload)
    return
  end
  local packed = at + 3
  for scan = 0, k - 1 do
    local scan_tree = tree:add(tvb(packed + math.floor(scan * 7 * 3 / 2), math.ceil(7 * 3 / 2)), "Scan " .. scan)
    for c = 1, 7 do
      local index = scan * 7 + (c - 1)
      local pair = packed + 3 * math.floor(index / 2)
      local code
      if index % 2 == 0 then
        code = tvb(pair, 1):uint() + bit32.lshift(bit32.band(tvb(pair + 1, 1):uint(), 0x0F), 8)
      else
        code = bit32.rshift(tvb(pair + 1, 1):uint(), 4) + bit32.lshift(tvb(pair + 2, 1):uint(), 4)
      end
      local range = tvb(pair + (index % 2), 2)
      scan_tree:add(f["code_" .. CHANNELS[c]], range, code)
      scan_tree:add(f["unit_" .. CHANNELS[c]], range, code_to_unit(c, code))
    end
  end
  if (k * 7) % 2 == 1 then
    local pad = bit32.rshift(tvb(at + n - 1, 1):uint(), 4)
    local item = tree:add(f.padding, tvb(at + n - 1, 1), pad)
    if pad ~= 0 then item:add_proto_expert_info(e.payload, "odd last code's padding nibble is not 0") end
  end
end

local function add_status(tree, tvb, at)
  local pos = at
  for _, spec in ipairs(STATUS_FIELDS) do
    tree:add_le(f["status_" .. spec[1]], tvb(pos, spec[2]))
    pos = pos + spec[2]
  end
  local state = tvb(at + 35, 1):uint()
  tree:add(f.transmitting, tvb(at + 35, 1), bit32.band(state, 1) ~= 0)
  tree:add(f.boot_marker, tvb(at + 35, 1), bit32.band(state, 2) ~= 0)
end

local function add_ack(tree, tvb, at, n)
  tree:add_le(f.ack_sequence, tvb(at, 2))
  tree:add(f.ack_type, tvb(at + 2, 1))
  tree:add(f.ack_status, tvb(at + 3, 1))
  if n > 4 then
    if tvb(at + 3, 1):uint() ~= 0 then
      tree:add(f.payload_status, "data with a status other than 0"):add_proto_expert_info(e.payload)
    end
    tree:add_le(f.ack_offset, tvb(at + 4, 2))
    tree:add(f.ack_data, tvb(at + 6, n - 6))
  end
end

-- One uplink candidate at `at` (its sync word already matched). Returns the bytes it takes if it was
-- accepted, or nil to hunt on from the next byte.
local function dissect_uplink(tvb, pinfo, root, at, s, r, base_offset)
  local available = tvb:len() - at
  if available < 4 then return nil end
  local vt, n = tvb(at + 2, 1):uint(), tvb(at + 3, 1):uint()
  if not uplink_header_ok(vt, n) then
    root:add_proto_expert_info(e.header, "header rejected at byte " .. at)
    return nil
  end
  local total = 12 + n
  local tree = root:add(hil, tvb(at, math.min(total, available)), "HIL radio uplink packet")
  tree:add(f.direction, "uplink")
  tree:add(f.sync, tvb(at, 2))
  tree:add(f.offset, UInt64.new(base_offset + at))
  tree:add(f.version, tvb(at + 2, 1))
  tree:add(f.type, tvb(at + 2, 1))
  tree:add(f.type_name, TYPE_NAMES[bit32.band(vt, 0x0F)])
  tree:add(f.length, tvb(at + 3, 1))
  if available < 10 then
    tree:add(f.truncated, available):add_proto_expert_info(e.truncated)
    return nil
  end
  local seq = tvb(at + 4, 2):le_uint()
  tree:add_le(f.sequence, tvb(at + 4, 2))
  tree:add_le(f.device_time, tvb(at + 6, 4))
  if available < total then
    tree:add(f.truncated, available):add_proto_expert_info(e.truncated)
    return nil
  end
  local received, computed = tvb(at + 10 + n, 2):le_uint(), crc16(tvb, at + 2, 8 + n)
  local t = bit32.band(vt, 0x0F)
  local payload = tree:add(n > 0 and tvb(at + 10, n) or tvb(at + 10, 0), "Payload (" .. TYPE_NAMES[t] .. ")")
  if t == 1 then add_samples(payload, tvb, at + 10, n)
  elseif t == 2 then add_status(payload, tvb, at + 10)
  else add_ack(payload, tvb, at + 10, n) end
  tree:add_le(f.crc, tvb(at + 10 + n, 2))
  tree:add(f.crc_computed, computed)
  -- The verdicts of the first pass, kept per frame and candidate.
  local key = at
  if not r[key] then
    local skipped = base_offset + at - s.accepted_end
    if received ~= computed then
      r[key] = { crc = "bad", verdict = "crc_rejected", missing = 0, skipped = skipped }
    else
      local boot_info = nil
      if t == 2 then
        boot_info = { marker = bit32.band(tvb(at + 10 + 35, 1):uint(), 2) ~= 0,
                      resets = tvb(at + 10 + 32, 2):le_uint(), uptime = tvb(at + 10 + 18, 4):le_uint() }
      end
      local verdict, missing = judge(s, seq, boot_info)
      r[key] = { crc = "ok", verdict = verdict, missing = missing, skipped = skipped }
      s.accepted_end = base_offset + at + total
    end
  end
  local v = r[key]
  local crc_item = tree:add(f.crc_status, v.crc)
  if v.crc == "bad" then crc_item:add_proto_expert_info(e.crc) end
  local verdict_item = tree:add(f.verdict, v.verdict)
  if e[v.verdict] then verdict_item:add_proto_expert_info(e[v.verdict]) end
  tree:add(f.missing, v.missing)
  tree:add(f.skipped, UInt64.new(v.skipped))
  pinfo.cols.info:append(string.format("%s seq %d %s%s; ", TYPE_NAMES[t], seq, v.verdict,
                                       v.missing > 0 and (" (" .. v.missing .. " missing)") or ""))
  if v.crc == "bad" then return nil end
  return total
end

local function dissect_command(tvb, pinfo, root, at)
  local available = tvb:len() - at
  if available < 6 then return nil end
  local vt, n = tvb(at + 2, 1):uint(), tvb(at + 3, 1):uint()
  if bit32.rshift(vt, 4) ~= 1 or n > 66 then
    root:add_proto_expert_info(e.header, "command header rejected at byte " .. at)
    return nil
  end
  local total = 8 + n
  local tree = root:add(hil, tvb(at, math.min(total, available)), "HIL radio command")
  tree:add(f.direction, "downlink")
  tree:add(f.sync, tvb(at, 2))
  tree:add(f.version, tvb(at + 2, 1))
  tree:add(f.cmd_type, tvb(at + 2, 1))
  tree:add(f.length, tvb(at + 3, 1))
  tree:add_le(f.cmd_sequence, tvb(at + 4, 2))
  if available < total then
    tree:add(f.truncated, available):add_proto_expert_info(e.truncated)
    return nil
  end
  local t = bit32.band(vt, 0x0F)
  if n > 0 then
    local p = tree:add(f.cmd_payload, tvb(at + 6, n))
    if t == 10 and n == 2 then p:add_le(f.cmd_period, tvb(at + 6, 2)) end
    if (t == 11 or t == 12) and n >= 3 then
      p:add_le(f.cmd_offset, tvb(at + 6, 2))
      if t == 11 then p:add(f.cmd_nvm_length, tvb(at + 8, 1)) end
    end
    if (t == 13 or t == 14) and n == 1 then p:add(f.cmd_key, tvb(at + 6, 1)) end
  end
  local received, computed = tvb(at + 6 + n, 2):le_uint(), crc16(tvb, at + 2, 4 + n)
  tree:add_le(f.crc, tvb(at + 6 + n, 2))
  tree:add(f.crc_computed, computed)
  local crc_item = tree:add(f.crc_status, received == computed and "ok" or "bad")
  if received ~= computed then crc_item:add_proto_expert_info(e.crc) end
  pinfo.cols.info:append(string.format("command %s seq %d; ", COMMAND_NAMES[t] or ("type " .. t),
                                       tvb(at + 4, 2):le_uint()))
  if received ~= computed then return nil end
  return total
end

function hil.dissector(tvb, pinfo, root)
  pinfo.cols.protocol = "HIL radio"
  pinfo.cols.info = ""
  local id_info = interface_field()
  local id = id_info and id_info.value or 0
  local s = stream_of(id)
  local frame = pinfo.number
  local first_pass = results[frame] == nil
  if first_pass then results[frame] = { base = s.bytes } end
  local r = results[frame]
  local at = 0
  local len = tvb:len()
  while at + 1 < len do
    local b0, b1 = tvb(at, 1):uint(), tvb(at + 1, 1):uint()
    local taken = nil
    if b0 == 0xEB and b1 == 0x90 then
      taken = dissect_uplink(tvb, pinfo, root, at, s, r, r.base)
    elseif b0 == 0x14 and b1 == 0x6F then
      taken = dissect_command(tvb, pinfo, root, at)
    end
    at = at + (taken or 1)
  end
  if first_pass then s.bytes = s.bytes + len end
  return len
end

local encap = (wtap_encaps and wtap_encaps.USER0) or wtap.USER0
DissectorTable.get("wtap_encap"):add(encap, hil)
