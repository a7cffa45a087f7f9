// The FDCAN message RAM's element and filter encodings (RM0440 44.3.3/44.3.4) against
// words computed by hand from the manual's bit fields.
#include <gtest/gtest.h>

#include "pvg/stm32g4/fdcan_message_ram.hpp"

namespace pvg::stm32g4::fdcan {
namespace {

hal::CanFrame frame(std::uint32_t id, bool extended, bool fd, bool brs, std::uint8_t length) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.fd = fd;
  f.bit_rate_switch = brs;
  f.length = length;
  for (std::uint8_t i = 0; i < length; ++i) f.data[i] = i;
  return f;
}

TEST(FdcanMessageRam, LayoutIsRm0440sFixedOneOf212Words) {
  EXPECT_EQ(kMessageRamBytes, 212u * 4u);
  EXPECT_EQ(kRxFifo0Offset, 0x0B0u);
  EXPECT_EQ(kTxBufferOffset, 0x278u);
}

TEST(FdcanMessageRam, AStandardFdFrameEncodesToTheHandComputedWords) {
  // ID 0x123 in bits 28:18; T1: FDF (bit 21) | BRS (bit 20) | DLC 9 (12 bytes) in 19:16.
  const Element e = encode_tx(frame(0x123, false, true, true, 12));
  EXPECT_EQ(e[0], 0x048C'0000u);
  EXPECT_EQ(e[1], 0x0039'0000u);
  EXPECT_EQ(e[2], 0x0302'0100u);  // byte 0 in bits 7:0
  EXPECT_EQ(e[3], 0x0706'0504u);
  EXPECT_EQ(e[4], 0x0B0A'0908u);
  EXPECT_EQ(e[5], 0u);
}

TEST(FdcanMessageRam, AnExtendedClassicFrameSetsXtdAndAPlainDlc) {
  const Element e = encode_tx(frame(0x1ABC'DE0F, true, false, false, 3), 0x5A, true);
  EXPECT_EQ(e[0], 0x5ABC'DE0Fu);           // XTD (bit 30) | the 29-bit ID
  EXPECT_EQ(e[1], 0x5A83'0000u);           // MM 0x5A in 31:24, EFC (bit 23), DLC 3
  EXPECT_EQ(e[2], 0x0002'0100u);
}

TEST(FdcanMessageRam, EveryLengthAndFormatSurvivesEncodeAndDecode) {
  for (bool fd : {false, true}) {
    for (std::uint8_t length : hal::kFdLengths) {
      if (!fd && length > 8) continue;
      for (bool extended : {false, true}) {
        const hal::CanFrame f = frame(extended ? 0x1234567 : 0x7FF, extended, fd, fd, length);
        const auto back = decode_rx(encode_tx(f));
        ASSERT_TRUE(back.has_value());
        EXPECT_EQ(back->id, f.id);
        EXPECT_EQ(back->extended, extended);
        EXPECT_EQ(back->fd, fd);
        EXPECT_EQ(back->bit_rate_switch, fd);
        ASSERT_EQ(back->length, length);
        for (std::uint8_t i = 0; i < length; ++i) EXPECT_EQ(back->data[i], i);
      }
    }
  }
}

TEST(FdcanMessageRam, AClassicDlcAbove8Carries8BytesAndARemoteFrameIsNotAFrame) {
  Element e{};
  e[0] = 0x100u << 18;
  e[1] = 12u << 16;  // DLC 12, FDF 0
  EXPECT_EQ(decode_rx(e)->length, 8);
  e[1] |= 1u << 21;  // the same DLC in an FD frame: 24 bytes
  EXPECT_EQ(decode_rx(e)->length, 24);
  e[0] |= 1u << 29;  // RTR
  EXPECT_FALSE(decode_rx(e).has_value());
}

TEST(FdcanMessageRam, TheRxMetadataIsReadFromR0AndR1) {
  Element e{};
  e[0] = (1u << 31) | (0x080u << 18);              // ESI, ID 0x080
  e[1] = (1u << 31) | (5u << 24) | (8u << 16) | 0xBEEF;  // ANMF, FIDX 5, DLC 8, RXTS
  RxMeta meta;
  ASSERT_TRUE(decode_rx(e, &meta).has_value());
  EXPECT_EQ(meta.timestamp, 0xBEEF);
  EXPECT_EQ(meta.filter_index, 5);
  EXPECT_TRUE(meta.accepted_non_matching);
  EXPECT_TRUE(meta.error_passive_sender);
}

TEST(FdcanMessageRam, FilterElementsEncodeTheirFields) {
  // SFT classic (2) | SFEC FIFO 0 (1) | SFID1 0x180 | SFID2 (mask) 0x780.
  EXPECT_EQ(standard_filter(FilterType::classic, FilterAction::fifo0, 0x180, 0x780), 0x8980'0780u);
  EXPECT_EQ(standard_filter(FilterType::range, FilterAction::fifo1, 0x000, 0x7FF), 0x1000'07FFu);
  const auto x = extended_filter(FilterType::dual, FilterAction::reject, 0x1000, 0x1FFF'FFFF);
  EXPECT_EQ(x[0], 0x6000'1000u);  // EFEC reject (3) in 31:29
  EXPECT_EQ(x[1], 0x5FFF'FFFFu);  // EFT dual (1) in 31:30
}

TEST(FdcanMessageRam, StandardFilterMatchingFollowsEachType) {
  const std::uint32_t mask = standard_filter(FilterType::classic, FilterAction::fifo0, 0x180, 0x780);
  EXPECT_EQ(standard_filter_match(mask, 0x181), FilterAction::fifo0);  // 0x18x: the TPDO1s
  EXPECT_FALSE(standard_filter_match(mask, 0x201).has_value());
  const std::uint32_t range = standard_filter(FilterType::range, FilterAction::fifo1, 0x700, 0x77F);
  EXPECT_EQ(standard_filter_match(range, 0x77F), FilterAction::fifo1);
  EXPECT_FALSE(standard_filter_match(range, 0x780).has_value());
  const std::uint32_t dual = standard_filter(FilterType::dual, FilterAction::reject, 0x080, 0x000);
  EXPECT_EQ(standard_filter_match(dual, 0x000), FilterAction::reject);
  EXPECT_FALSE(standard_filter_match(kStandardFilterDisabled, 0x000).has_value());
}

}  // namespace
}  // namespace pvg::stm32g4::fdcan
