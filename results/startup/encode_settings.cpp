#include <png.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfThreading.h>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>
#include <string>
#include <algorithm>
static double cpu(){timespec t; clock_gettime(CLOCK_MONOTONIC,&t); return t.tv_sec*1e3+t.tv_nsec*1e-6;}
static double pcpu(){timespec t; clock_gettime(CLOCK_PROCESS_CPUTIME_ID,&t); return t.tv_sec*1e3+t.tv_nsec*1e-6;}
static void app(png_structp p, png_bytep d, png_size_t n){auto*o=(std::vector<unsigned char>*)png_get_io_ptr(p); o->insert(o->end(),d,d+n);}
static void fl(png_structp){}
std::vector<unsigned char> enc(const std::vector<unsigned char>& px,int w,int h,int c,int level,int filt,int strategy){
  std::vector<unsigned char> out; out.reserve(px.size());
  png_structp p=png_create_write_struct(PNG_LIBPNG_VER_STRING,0,0,0); png_infop i=png_create_info_struct(p);
  if(setjmp(png_jmpbuf(p))) abort();
  png_set_write_fn(p,&out,app,fl);
  png_set_IHDR(p,i,w,h,8,c==3?PNG_COLOR_TYPE_RGB:PNG_COLOR_TYPE_RGB_ALPHA,0,0,0);
  if(level>=0) png_set_compression_level(p,level);
  if(filt>=0) png_set_filter(p,0,filt);
  if(strategy>=0) png_set_compression_strategy(p,strategy);
  png_write_info(p,i);
  for(int y=0;y<h;++y) png_write_row(p,(png_bytep)px.data()+size_t(y)*w*c);
  png_write_end(p,i); png_destroy_write_struct(&p,&i); return out;}
class Mem: public Imf::OStream{public: Mem():Imf::OStream("m"){} std::vector<char> b; size_t pos=0;
 void write(const char c[],int n) override{ if(pos+n>b.size()) b.resize(pos+n); memcpy(b.data()+pos,c,n); pos+=n;}
 uint64_t tellp() override{return pos;} void seekp(uint64_t p) override{pos=p;}};
int main(int argc,char**argv){
  FILE*f=fopen(argv[1],"rb"); png_structp p=png_create_read_struct(PNG_LIBPNG_VER_STRING,0,0,0); png_infop i=png_create_info_struct(p);
  png_init_io(p,f); png_read_info(p,i); int w=png_get_image_width(p,i),h=png_get_image_height(p,i),c=png_get_channels(p,i);
  std::vector<unsigned char> px(size_t(w)*h*c); for(int y=0;y<h;++y) png_read_row(p,px.data()+size_t(y)*w*c,0); fclose(f);
  printf("%dx%dx%d\n",w,h,c);
  struct S{const char*n;int l,f,s;} ss[]={{"libpng default (6, adaptive)",-1,-1,-1},{"level 6 none",6,PNG_FILTER_NONE,-1},{"level 1 adaptive",1,PNG_ALL_FILTERS,-1},
   {"level 1 none",1,PNG_FILTER_NONE,-1},{"level 1 sub",1,PNG_FILTER_SUB,-1},{"level 1 up",1,PNG_FILTER_UP,-1},{"level 1 paeth",1,PNG_FILTER_PAETH,-1},{"level 2 sub",2,PNG_FILTER_SUB,-1},{"level 3 sub",3,PNG_FILTER_SUB,-1},{"level 6 sub",6,PNG_FILTER_SUB,-1},{"level 1 up rle",1,PNG_FILTER_UP,3},{"level 0 none",0,PNG_FILTER_NONE,-1}};
  for(auto s:ss){ double best=1e9,bestc=1e9; size_t n=0; for(int r=0;r<15;++r){double t=cpu(),tc=pcpu(); n=enc(px,w,h,c,s.l,s.f,s.s).size(); best=std::min(best,cpu()-t);bestc=std::min(bestc,pcpu()-tc);} printf("PNG %-30s %8.2f ms (cpu %6.2f) %8zu bytes\n",s.n,best,bestc,n);}
  // EXR: float RGBA from the PNG
  std::vector<float> fx(size_t(w)*h*4); for(size_t k=0;k<size_t(w)*h;++k){for(int j=0;j<3;++j) fx[k*4+j]=px[k*c+j]/255.f*1.3f+1e-3f*(k%7); fx[k*4+3]=px[k*c]/255.f;}
  if(argc>2){ // real exr
    Imf::InputFile in(argv[2]); auto dw=in.header().dataWindow(); Imf::FrameBuffer fb; const char* nm[]={"R","G","B","A"};
    for(int j=0;j<4;++j) fb.insert(nm[j],Imf::Slice(Imf::FLOAT,(char*)(fx.data()+j),16,16*w)); in.setFrameBuffer(fb); in.readPixels(dw.min.y,dw.max.y);}
  for(int threads: {0,2}) for (auto comp: {Imf::ZIP_COMPRESSION, Imf::RLE_COMPRESSION, Imf::NO_COMPRESSION}) for (int lvl: {1,2,4,6}) {
    if (comp!=Imf::ZIP_COMPRESSION && lvl!=1) continue;
    Imf::setGlobalThreadCount(threads);
    double best=1e9, bestc=1e9; size_t n=0;
    for(int r=0;r<10;++r){ double t=cpu(); double tc=pcpu(); Imf::Header hd(w,h); hd.compression()=comp; hd.zipCompressionLevel()=lvl; Imf::FrameBuffer fb; const char* nm[]={"R","G","B","A"};
      for(int j=0;j<4;++j){hd.channels().insert(nm[j],Imf::Channel(Imf::FLOAT)); fb.insert(nm[j],Imf::Slice(Imf::FLOAT,(char*)(fx.data()+j),16,16*w));}
      Mem m; {Imf::OutputFile o(m,hd,threads); o.setFrameBuffer(fb); o.writePixels(h);} n=m.b.size(); best=std::min(best,cpu()-t); bestc=std::min(bestc,pcpu()-tc);}
    printf("EXR threads %d comp %d level %d: %8.2f ms (cpu %8.2f) %8zu bytes\n",threads,int(comp),lvl,best,bestc,n);}
}
