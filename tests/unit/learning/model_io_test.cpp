// Model file format: round trips and rejection of damaged files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_helpers.hpp"

namespace roachlab::learning {
namespace {

using Reason = ModelFormatError::Reason;

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("roachlab_learning_" + std::to_string(::getpid()) + "_" + name);
}

Reason reason_of(const std::vector<std::uint8_t>& bytes) {
  try {
    model_from_bytes(bytes);
  } catch (const ModelFormatError& e) {
    return e.reason();
  }
  ADD_FAILURE() << "damaged data was accepted";
  return Reason::kIo;
}

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void reseal(std::vector<std::uint8_t>& b) {
  put_u32(b, b.size() - 4, crc32(b.data(), b.size() - 4));
}

TEST(LearningModelIo, Crc32KnownValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0xCBF43926u);
}

template <class Model>
void round_trip(Model& m, const Matrix& cond) {
  test::random_normalizers(m, 31);
  test::randomize(m, 32);
  const Matrix state = test::random_matrix(24, 9, 33);
  const Matrix action = test::random_matrix(2, 9, 34);
  const Matrix before = m.predict(state, action, cond);

  const auto bytes = m.to_bytes();
  const Model from_bytes = Model::from_bytes(bytes.data(), bytes.size());
  EXPECT_EQ(from_bytes.predict(state, action, cond), before);
  EXPECT_EQ(from_bytes.input_normalizer(), m.input_normalizer());
  EXPECT_EQ(from_bytes.output_normalizer(), m.output_normalizer());
  EXPECT_EQ(from_bytes.to_bytes(), bytes);

  const auto path = temp_file(std::string(to_string(m.kind())) + ".rlm");
  m.save(path);
  const Model loaded = Model::load(path);
  EXPECT_EQ(loaded.predict(state, action, cond), before);
  const auto any = load_model(path);
  EXPECT_EQ(any->kind(), m.kind());
  EXPECT_EQ(any->predict(state, action, cond), before);
  std::filesystem::remove(path);
}

TEST(LearningModelIo, RoundTripAllKinds) {
  PlainModelSettings ps;
  ps.hidden = {30, 20, 10};
  PlainModel p(ps);
  round_trip(p, Matrix());
  ImageConditionedModel im(test::small_image());
  round_trip(im, test::random_matrix(6, 9, 35));
  OneHotConditionedModel oh;
  Matrix c = Matrix::Zero(4, 9);
  c.row(1).setOnes();
  round_trip(oh, c);
}

TEST(LearningModelIo, DefaultPlainModelFileSize) {
  PlainModel m;
  // header 24 + layout 16 + arch 4+8 + normalisers 2*(4+4*23*2... ) + layers + crc: just check
  // it holds every parameter once.
  EXPECT_GT(m.to_bytes().size(), m.parameter_count() * 4);
  EXPECT_LT(m.to_bytes().size(), m.parameter_count() * 4 + 1024);
}

TEST(LearningModelIo, TruncatedAtEveryLengthIsRejected) {
  PlainModelSettings s;
  s.hidden = {4};
  const auto bytes = PlainModel(s).to_bytes();
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(len));
    const Reason r = reason_of(cut);
    if (len >= 8) {
      EXPECT_EQ(r, Reason::kTruncated) << "length " << len;
    }
  }
  try {
    model_from_bytes(std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 1));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(LearningModelIo, EveryFlippedPayloadByteIsACorruptionError) {
  ImageConditionedModel m(test::small_image());
  const auto bytes = m.to_bytes();
  for (std::size_t i = 24; i < bytes.size(); ++i) {
    auto bad = bytes;
    bad[i] ^= 0x10;
    EXPECT_EQ(reason_of(bad), Reason::kChecksumMismatch) << "byte " << i;
  }
  auto bad = bytes;
  bad[bytes.size() / 2] ^= 0xFF;
  try {
    model_from_bytes(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST(LearningModelIo, HeadingFrameModelsAreVersionTwoWorldModelsStayVersionOne) {
  PlainModelSettings ps{{}, {5}, 3};
  EXPECT_EQ(PlainModel(ps).to_bytes()[8], 1);  // unchanged bytes for the world frame
  ps.layout.frame = Frame::kHeading;
  PlainModel heading(ps);
  test::randomize(heading, 5);
  const auto bytes = heading.to_bytes();
  EXPECT_EQ(bytes[8], 2);
  const auto back = model_from_bytes(bytes);
  EXPECT_EQ(back->layout().frame, Frame::kHeading);
  EXPECT_EQ(back->to_bytes(), bytes);
  OneHotModelSettings hs = test::small_one_hot();
  hs.layout.frame = Frame::kHeading;
  OneHotConditionedModel oh(hs);
  EXPECT_EQ(model_from_bytes(oh.to_bytes())->layout().frame, Frame::kHeading);
  // an unknown frame value is malformed
  auto bad = bytes;
  put_u32(bad, 24 + 16, 7);
  reseal(bad);
  EXPECT_EQ(reason_of(bad), Reason::kMalformed);
}

TEST(LearningModelIo, HeaderProblemsAreNamed) {
  const auto bytes = PlainModel(PlainModelSettings{{}, {3}, 1}).to_bytes();
  auto magic = bytes;
  magic[0] = 'X';
  EXPECT_EQ(reason_of(magic), Reason::kBadMagic);

  auto version = bytes;
  put_u32(version, 8, 3);
  reseal(version);
  EXPECT_EQ(reason_of(version), Reason::kUnsupportedVersion);
  try {
    model_from_bytes(version);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 3"), std::string::npos) << e.what();
  }

  auto kind = bytes;
  put_u32(kind, 12, 9);
  reseal(kind);
  EXPECT_EQ(reason_of(kind), Reason::kUnknownKind);

  auto trailing = bytes;
  trailing.push_back(0);
  EXPECT_EQ(reason_of(trailing), Reason::kMalformed);

  // A valid image-model file where the architecture claims another kind: the payload does not
  // match what that kind needs (resealed, so only the consistency checks can catch it).
  auto swapped = ImageConditionedModel(test::small_image()).to_bytes();
  put_u32(swapped, 12, static_cast<std::uint32_t>(ModelKind::kPlain));
  reseal(swapped);
  EXPECT_EQ(reason_of(swapped), Reason::kMalformed);
}

TEST(LearningModelIo, WrongKindIsRejectedByTypedLoad) {
  const auto path = temp_file("kind.rlm");
  ImageConditionedModel(test::small_image()).save(path);
  try {
    PlainModel::load(path);
    FAIL() << "loaded an image model as a plain model";
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(e.reason(), Reason::kWrongKind);
    EXPECT_NE(std::string(e.what()).find("image-conditioned"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(OneHotConditionedModel::load(path), ModelFormatError);
  EXPECT_NO_THROW(ImageConditionedModel::load(path));
  std::filesystem::remove(path);
}

TEST(LearningModelIo, MissingFileAndCorruptFileOnDisk) {
  const auto missing = temp_file("does_not_exist.rlm");
  try {
    load_model(missing);
    FAIL();
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(e.reason(), Reason::kIo);
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
  }
  const auto path = temp_file("corrupt.rlm");
  auto bytes = PlainModel(PlainModelSettings{{}, {8}, 1}).to_bytes();
  bytes[100] ^= 1;
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
  }
  try {
    PlainModel::load(path);
    FAIL();
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(e.reason(), Reason::kChecksumMismatch);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace roachlab::learning
